// RK4 with exact event location: table contact (inside the outline only), net, floor, hitting
// plane; event times against analytic cases; no event missed between steps.
#include <gtest/gtest.h>

#include <cmath>

#include "topspin/physics/propagator.h"

using namespace topspin::physics;

namespace {
Model vacuum() {
  Model m = preset("topspin");
  m.flight.drag = false;
  m.flight.magnus = false;
  return m;
}
}  // namespace

TEST(Events, DropOntoTableAtAnalyticTime) {
  const Model m = vacuum();
  const Propagator prop(m);
  BallState s;
  s.p = Eigen::Vector3d(-0.5, 0.2, 0.5);
  FlyOptions o;
  o.dt = 0.05;  // much larger than the tolerance: the location must be exact anyway
  o.max_bounces = 1;
  o.hit_plane.enabled = false;
  const FlightResult r = prop.fly(s, o);
  ASSERT_NE(r.firstBounce(), nullptr);
  const double t = std::sqrt(2 * (0.5 - 0.02) / m.flight.gravity);
  EXPECT_NEAR(r.firstBounce()->before.t, t, 1e-6);
  EXPECT_NEAR(r.firstBounce()->before.p.z(), 0.02, 1e-9);
  EXPECT_NEAR(r.firstBounce()->after.v.z(), 0.93 * m.flight.gravity * t, 1e-6);
}

TEST(Events, HitPlaneAtAnalyticTime) {
  const Propagator prop(vacuum());
  BallState s;
  s.p = Eigen::Vector3d(1.0, 0, 0.3);
  s.v = Eigen::Vector3d(-4.0, 0.5, 3.0);
  FlyOptions o;
  o.dt = 0.02;
  const FlightResult r = prop.fly(s, o);
  ASSERT_NE(r.hit(), nullptr);
  EXPECT_NEAR(r.hit()->before.t, (1.0 + 1.37) / 4.0, 1e-6);
  EXPECT_NEAR(r.hit()->before.p.x(), -1.37, 1e-6);
}

TEST(Events, HeightPlaneAfterBounce) {
  const Model m = vacuum();
  const Propagator prop(m);
  BallState s;
  s.p = Eigen::Vector3d(0.5, 0, 0.3);
  s.v = Eigen::Vector3d(-1.0, 0, 0);
  FlyOptions o;
  o.hit_plane.axis = HitPlane::Axis::kZ;
  o.hit_plane.value = 0.2;
  const FlightResult r = prop.fly(s, o);
  ASSERT_NE(r.hit(), nullptr);
  ASSERT_NE(r.firstBounce(), nullptr);
  EXPECT_GT(r.hit()->before.t, r.firstBounce()->before.t);
  EXPECT_NEAR(r.hit()->before.p.z(), 0.2, 1e-6);
  EXPECT_LT(r.hit()->before.v.z(), 0.0);
}

TEST(Events, NoBounceOutsideTheOutlineThenFloor) {
  const Model m = vacuum();
  const Propagator prop(m);
  BallState s;
  s.p = Eigen::Vector3d(0.0, 1.0, 0.3);  // beside the table
  FlyOptions o;
  o.dt = 0.05;
  o.hit_plane.enabled = false;
  const FlightResult r = prop.fly(s, o);
  EXPECT_EQ(r.firstBounce(), nullptr);
  ASSERT_FALSE(r.events.empty());
  EXPECT_EQ(r.events.back().type, EventType::kFloor);
  EXPECT_NEAR(r.events.back().before.t, std::sqrt(2 * (0.3 + 0.76 - 0.02) / m.flight.gravity), 1e-6);
}

TEST(Events, NetIsHit) {
  const Propagator prop(vacuum());
  BallState s;
  s.p = Eigen::Vector3d(0.5, 0, 0.1);  // below the net top
  s.v = Eigen::Vector3d(-5.0, 0, 0.3);
  FlyOptions o;
  const FlightResult r = prop.fly(s, o);
  ASSERT_FALSE(r.events.empty());
  EXPECT_EQ(r.events.front().type, EventType::kNet);
  EXPECT_NEAR(r.events.front().before.p.x(), 0.0, 1e-6);
}

TEST(Events, GrazingContactInsideOneStepIsNotMissed) {
  // Strong backspin lift makes z(t) convex: the ball dips to the table and would climb back
  // within one large step. The contact must still be found.
  Model m = preset("chen2010");
  m.flight.k_m = 0.02;
  const Propagator prop(m);
  BallState s;
  s.p = Eigen::Vector3d(0.3, 0, 0.0215);
  s.v = Eigen::Vector3d(-8.0, 0, -0.6);
  s.w = Eigen::Vector3d(0, 600, 0);  // lift ω × v = +z, about 96 m/s^2 > g
  FlyOptions o;
  o.dt = 0.05;
  o.hit_plane.enabled = false;
  o.max_bounces = 1;
  // Check the premise: one plain step ends above the table.
  ASSERT_GT(prop.rk4Step(s, o.dt).p.z(), 0.02);
  const FlightResult r = prop.fly(s, o);
  ASSERT_NE(r.firstBounce(), nullptr);
  EXPECT_NEAR(r.firstBounce()->before.p.z(), 0.02, 1e-9);
  EXPECT_LT(r.firstBounce()->before.t, 0.05);
}

TEST(Events, StatesAtMatchFly) {
  const Propagator prop(preset("topspin"));
  BallState s;
  s.p = Eigen::Vector3d(1.6, 0.1, 0.3);
  s.v = Eigen::Vector3d(-6, 0.2, 1.3);
  s.w = Eigen::Vector3d(0, -150, 20);
  FlyOptions o;
  o.dt = 0.001;
  o.stop_at_hit = false;
  o.hit_plane.enabled = false;
  o.horizon = 0.6;
  const FlightResult r = prop.fly(s, o);
  ASSERT_NE(r.firstBounce(), nullptr);
  const std::vector<BallState> at = prop.statesAt(s, {0.1, 0.35, 0.55}, 0.005);
  for (const BallState& x : at) {
    const FlightResult upto = [&] {
      FlyOptions q = o;
      q.horizon = x.t;
      q.record = false;
      return prop.fly(s, q);
    }();
    EXPECT_LT((upto.final_state.p - x.p).norm(), 1e-6) << "t=" << x.t;
  }
}

TEST(Events, EulerBaselineBouncesToo) {
  const Propagator prop(preset("chen2010"));
  BallState s;
  s.p = Eigen::Vector3d(1.5, 0, 0.3);
  s.v = Eigen::Vector3d(-6, 0, 1.0);
  FlyOptions o;
  o.dt = 1e-4;
  const FlightResult e = prop.flyEuler(s, o);
  o.dt = 0.002;
  const FlightResult k = prop.fly(s, o);
  ASSERT_NE(e.firstBounce(), nullptr);
  ASSERT_NE(k.firstBounce(), nullptr);
  ASSERT_NE(e.hit(), nullptr);
  ASSERT_NE(k.hit(), nullptr);
  EXPECT_LT((e.firstBounce()->before.p - k.firstBounce()->before.p).norm(), 0.005);
  EXPECT_LT((e.hit()->before.p - k.hit()->before.p).norm(), 0.005);
}
