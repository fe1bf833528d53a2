// One event locator (physics/event_locator.h) serves physics::Propagator's events and the
// estimators' flows (estimation::locateBounce in flowWithBounces): on the same RK4 step both
// give the same contact time, the time is a root of the flow's contact height, and a crossing
// outside the outline is no bounce for either. Shots drawn at random (seeded): drag, Magnus
// and spin as the filter runs them.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "topspin/estimation/flight_dynamics.h"
#include "topspin/physics/event_locator.h"
#include "topspin/physics/propagator.h"

using namespace topspin;

namespace {

struct Step {
  physics::BallState s;  ///< the step's start, above the contact height and descending
  double h = 0.0;        ///< the step [s], long enough to reach the contact height
};

/// A ball `height` above the contact height, descending, spinning, at (x, y), and a step that
/// ends below the contact height (from the vacuum time, widened for drag and lift).
Step descending(std::mt19937* rng, double x, double y) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Step st;
  st.s.t = 0.3 * (1.0 + u(*rng));
  st.s.p = Eigen::Vector3d(x, y, 0.02 + 0.002 + 0.02 * (1.0 + u(*rng)));
  st.s.v = Eigen::Vector3d(4.0 * u(*rng), 1.0 * u(*rng), -1.0 - 2.0 * (1.0 + u(*rng)));
  st.s.w = 150.0 * Eigen::Vector3d(u(*rng), u(*rng), u(*rng));
  const double dz = st.s.p.z() - 0.02, vz = -st.s.v.z(), g = 9.81;
  const double t_vacuum = (-vz + std::sqrt(vz * vz + 2.0 * g * dz)) / g;
  st.h = 1.5 * t_vacuum + 0.002;
  return st;
}

/// The demo's model, its Propagator and the estimators' constants of the same flight.
struct Flight {
  physics::Model model = physics::preset("topspin");
  physics::Propagator prop{model};
  estimation::DynamicsConstants c = estimation::dynamicsConstants(model.flight);
  double contact_z = model.table.surface_z + model.flight.ball.radius;
};

/// A descending ball over the table (at most 1.25 m from the net, 0.56 m from the centre line
/// at the step's end), drawn from rng.
Step overTheTable(std::mt19937* rng) {
  std::uniform_real_distribution<double> ux(-1.0, 1.0), uy(-0.5, 0.5);
  const double x = ux(*rng), y = uy(*rng);
  return descending(rng, x, y);
}

}  // namespace

TEST(EventLocator, PropagatorAndEstimatorFlowGiveTheSameContactTime) {
  const Flight f;
  const physics::Model& model = f.model;
  const estimation::DynamicsConstants& c = f.c;
  const double contact_z = f.contact_z;
  std::mt19937 rng(18);
  for (int k = 0; k < 50; ++k) {
    const Step st = overTheTable(&rng);
    // The Propagator: one RK4 step of h, its table event.
    physics::FlyOptions o;
    o.dt = st.h;
    o.horizon = st.h;
    o.max_bounces = 1;
    o.hit_plane.enabled = false;
    const physics::FlightResult r = f.prop.fly(st.s, o);
    ASSERT_NE(r.firstBounce(), nullptr) << "shot " << k;
    const double t_prop = r.firstBounce()->before.t;
    // The estimators' flow: the same single RK4 step (max_step = h).
    const estimation::State9 x = estimation::toState9(st.s);
    const estimation::State9 xn = estimation::flow(c, x, st.h, st.h);
    ASSERT_LT(xn[2], contact_z);
    double tau = -1.0;
    ASSERT_TRUE(estimation::locateBounce(model, c, x, xn, st.h, st.h, &tau)) << "shot " << k;
    EXPECT_NEAR(st.s.t + tau, t_prop, 1e-9) << "shot " << k;
    // The time is the flow's contact, not only an agreement: the height there is the plane's.
    EXPECT_NEAR(estimation::flow(c, x, tau, st.h)[2], contact_z, 1e-9) << "shot " << k;
    EXPECT_NEAR(r.firstBounce()->before.p.z(), contact_z, 1e-9) << "shot " << k;
    // flowWithBounces bounces there: one bounce, and the state leaves the table upwards.
    int bounces = 0;
    estimation::Matrix9 F;
    const estimation::State9 after =
        estimation::flowWithBounces(model, c, x, st.h, st.h, &F, &bounces);
    EXPECT_EQ(bounces, 1) << "shot " << k;
    EXPECT_GT(after[5], 0.0) << "shot " << k;
    EXPECT_TRUE(F.allFinite());
  }
}

TEST(EventLocator, EstimatorFlowOverSeveralStepsLandsOnTheContactHeight) {
  // A stretch of several RK4 steps (as the filters flow between observations): the Hermite
  // bracket spans the whole stretch and Newton runs on the multi-step flow.
  const Flight f;
  std::mt19937 rng(181);
  for (int k = 0; k < 30; ++k) {
    const Step st = overTheTable(&rng);
    const double max_step = st.h / 4.0;
    const estimation::State9 x = estimation::toState9(st.s);
    const estimation::State9 xn = estimation::flow(f.c, x, st.h, max_step);
    double tau = -1.0;
    ASSERT_TRUE(estimation::locateBounce(f.model, f.c, x, xn, st.h, max_step, &tau));
    EXPECT_GT(tau, 0.0);
    EXPECT_LT(tau, st.h);
    EXPECT_NEAR(estimation::flow(f.c, x, tau, max_step)[2], f.contact_z, 1e-9) << "shot " << k;
  }
}

TEST(EventLocator, OutsideTheOutlineNeitherBounces) {
  const Flight f;
  std::mt19937 rng(182);
  std::uniform_real_distribution<double> side(0.0, 1.0);
  for (int k = 0; k < 20; ++k) {
    // Beyond an end line or a side line, far enough that the ball stays off the table.
    const bool end = side(rng) < 0.5;
    const double x = end ? (side(rng) < 0.5 ? -1.7 : 1.7) : 0.3;
    const double y = end ? 0.0 : (side(rng) < 0.5 ? -1.0 : 1.0);
    Step st = descending(&rng, x, y);
    st.s.v.x() = 0.0;
    st.s.v.y() = 0.0;
    physics::FlyOptions o;
    o.dt = st.h;
    o.horizon = st.h;
    o.hit_plane.enabled = false;
    EXPECT_EQ(f.prop.fly(st.s, o).firstBounce(), nullptr) << "shot " << k;
    const estimation::State9 x9 = estimation::toState9(st.s);
    const estimation::State9 xn = estimation::flow(f.c, x9, st.h, st.h);
    double tau = -1.0;
    EXPECT_FALSE(estimation::locateBounce(f.model, f.c, x9, xn, st.h, st.h, &tau))
        << "shot " << k;
    int bounces = -1;
    estimation::flowWithBounces(f.model, f.c, x9, st.h, st.h, nullptr, &bounces);
    EXPECT_EQ(bounces, 0);
  }
}

TEST(EventLocator, HermiteBracketFindsADipBetweenItsEnds) {
  // Both ends above the plane, the path dipping below in between (a ball thrown down and
  // pulled back up): the interpolant's interior minimum brackets it; no crossing without one.
  const physics::EventSurface g{Eigen::Vector3d::UnitZ(), 0.0};
  const physics::EventPoint a{Eigen::Vector3d(0, 0, 0.01), Eigen::Vector3d(0, 0, -1.0)};
  const physics::EventPoint b{Eigen::Vector3d(0, 0, 0.01), Eigen::Vector3d(0, 0, 1.0)};
  double lo = -1, hi = -1;
  ASSERT_TRUE(physics::hermiteBracket(g, a, b, 0.1, &lo, &hi));
  EXPECT_GE(lo, 0.0);
  EXPECT_LT(lo, hi);
  EXPECT_LE(hi, 0.1);
  const double root = physics::hermiteRoot(g, a, b, 0.1, lo, hi);
  EXPECT_GE(root, lo);
  EXPECT_LE(root, hi);
  const physics::EventPoint up{Eigen::Vector3d(0, 0, 0.01), Eigen::Vector3d(0, 0, 0.1)};
  EXPECT_FALSE(physics::hermiteBracket(g, up, up, 0.1, &lo, &hi));
  const physics::EventPoint below{Eigen::Vector3d(0, 0, -0.01), Eigen::Vector3d(0, 0, -1.0)};
  EXPECT_FALSE(physics::hermiteBracket(g, below, a, 0.1, &lo, &hi));  // already past
}
