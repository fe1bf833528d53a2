// Tuning the flight on its own (issue 8): tune::preBounceFlights keeps each flight's samples
// before its first bounce and clear of the table, `tuneModel` on them recovers a drag law chosen
// at random (C_D = a_D + c_DS r|ω|/|u|, b_D = 0) with latent spins while the world's rebound
// differs from the base model's (it cannot leak into the drag), and the latent spin stays
// bounded where it is unobservable (along the velocity).
#include <algorithm>
#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "topspin/audit/fit.h"
#include "topspin/physics/model.h"
#include "topspin/physics/propagator.h"
#include "topspin/tune/segment.h"
#include "topspin/tune/tune.h"

using namespace topspin;

namespace {

/// topspin's model with 002's axis term off (b_D = 0): drag depends on the spin only by c_DS.
physics::Model baseNoAxisDrag() {
  physics::Model m = physics::preset("topspin");
  m.flight.b_D = 0.0;
  return m;
}

/// Flights along +x from the robot's end with one bounce, 180 Hz, `noise` [m] per axis; spins of
/// random size (30-350 rad/s) about random axes; no spin columns (latent).
std::vector<io::Trajectory> shots(const physics::Model& world, int n, double noise,
                                  std::mt19937* rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::normal_distribution<double> g(0.0, 1.0);
  const physics::Propagator prop(world);
  std::vector<io::Trajectory> out;
  for (int i = 0; i < n; ++i) {
    physics::BallState s;
    s.p = Eigen::Vector3d(-1.3, 0.2 * u(*rng), 0.33 + 0.02 * u(*rng));
    s.v = Eigen::Vector3d(5.0 + 0.8 * u(*rng), 0.2 * u(*rng), 1.6 + 0.3 * u(*rng));
    s.w = Eigen::Vector3d(g(*rng), g(*rng), g(*rng)).normalized() *
          (30.0 + 320.0 * (0.5 + 0.5 * u(*rng)));
    std::vector<double> t;
    for (int k = 0; k < 150; ++k) t.push_back(k / 180.0);
    const auto st = prop.statesAt(s, t, 0.002);
    io::Trajectory tr;
    tr.id = "shot" + std::to_string(i);
    tr.has_spin = false;
    for (size_t k = 0; k < st.size() && st[k].p.x() < 1.9 && st[k].p.z() > 0.0; ++k) {
      tr.t.push_back(t[k]);
      tr.p.push_back(st[k].p + noise * Eigen::Vector3d(g(*rng), g(*rng), g(*rng)));
    }
    out.push_back(tr);
  }
  return out;
}

}  // namespace

TEST(PreBounceFlights, KeepsTheFlightPhaseClearOfTheTable) {
  std::mt19937 rng(7);
  const physics::Model m = physics::preset("topspin");
  const auto flights = tune::segmentFlights(shots(m, 4, 0.001, &rng), m);
  ASSERT_EQ(flights.size(), 4u);
  const double low = m.table.surface_z + m.rebound.radius + 0.03;
  const auto pre = tune::preBounceFlights(flights, m);
  ASSERT_EQ(pre.size(), 4u);
  for (size_t i = 0; i < pre.size(); ++i) {
    const auto& d = pre[i].data;
    EXPECT_EQ(d.bounce_index, -1);
    EXPECT_EQ(pre[i].bounces, 0);
    ASSERT_GE(flights[i].data.bounce_index, 10);
    // Every kept sample is before the measured bounce and above the clearance; the phase ends
    // where the ball comes down (the next sample of the flight is below it or the bounce).
    EXPECT_LT(d.t.back(), flights[i].data.t[static_cast<size_t>(flights[i].data.bounce_index)]);
    for (const auto& p : d.p) EXPECT_GE(p.z(), low);
    EXPECT_EQ(d.t.front(), flights[i].data.t.front());
    const size_t next = d.size();
    EXPECT_TRUE(flights[i].data.p[next].z() < low ||
                static_cast<int>(next) >= flights[i].data.bounce_index);
  }
  // Too few samples left: dropped.
  EXPECT_TRUE(tune::preBounceFlights(flights, m, 1000).empty());
}

TEST(PreBounceFlights, LatentSpinStaysBoundedAlongTheVelocity) {
  // With b_D = 0 and no spin drag, the spin along the velocity moves neither drag nor Magnus;
  // a short first window must not let it run off (a real flight went to 1.4e5 rad/s).
  std::mt19937 rng(11);
  const physics::Model m = baseNoAxisDrag();
  const auto flights = tune::preBounceFlights(tune::segmentFlights(shots(m, 6, 0.001, &rng), m), m);
  ASSERT_EQ(flights.size(), 6u);
  audit::ModelSpec spec;
  spec.base = m;
  spec.spin_known = false;
  spec.effects = {"drag", "magnus"};
  const std::vector<double> th = spec.initialShared();
  for (const auto& f : flights) {
    audit::Latent x;
    const double ssr = audit::fitLatentProgressive(spec, th, f.data, &x, true);
    const double rms = std::sqrt(ssr / (3.0 * static_cast<double>(f.data.size())));
    EXPECT_LT(rms, 0.002) << f.data.id;  // the 1 mm noise, not a diverged fit
    for (int i = 6; i < 9; ++i) EXPECT_LE(std::fabs(x[static_cast<size_t>(i)]), audit::kMaxLatentSpin);
  }
}

TEST(PreBounceFlights, TuneRecoversARandomDragLawDespiteAWrongRebound) {
  std::mt19937 rng(20261215);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const physics::Model base = baseNoAxisDrag();
  physics::Model world = base;
  world.flight.a_D = 0.30 + 0.15 * u(rng);
  world.flight.c_DS = 0.10 + 0.30 * u(rng);
  world.rebound.restitution = 0.80 + 0.08 * u(rng);  // unlike the base's 0.93
  world.rebound.friction = 0.10 + 0.10 * u(rng);     // unlike the base's 0.25
  const auto flights =
      tune::preBounceFlights(tune::segmentFlights(shots(world, 14, 0.0015, &rng), base), base);
  ASSERT_GE(flights.size(), 12u);
  tune::TuneOptions opt;
  opt.spin_known = false;
  opt.fit = {"e", "kd", "sd"};
  const tune::TuneResult r = tune::tuneModel(flights, base, opt);
  const tune::Parameter* ad = nullptr;
  const tune::Parameter* cds = nullptr;
  for (const auto& p : r.parameters) {
    if (p.name == "a_D") ad = &p;
    if (p.name == "c_DS") cds = &p;
  }
  ASSERT_TRUE(ad && cds);
  ASSERT_TRUE(std::isfinite(ad->sigma) && std::isfinite(cds->sigma));
  EXPECT_LT(std::fabs(ad->value - world.flight.a_D), std::max(3.0 * ad->sigma, 0.01))
      << "a_D true " << world.flight.a_D << " fitted " << ad->value << " +- " << ad->sigma;
  EXPECT_LT(std::fabs(cds->value - world.flight.c_DS), std::max(3.0 * cds->sigma, 0.02))
      << "c_DS true " << world.flight.c_DS << " fitted " << cds->value << " +- " << cds->sigma;
  EXPECT_LT(cds->sigma, 0.3 * world.flight.c_DS);  // informative
  EXPECT_LT(r.rmse_after_m, 1.2 * std::sqrt(3.0) * 0.0015);  // the noise, 3-D
  // The same flights with the drag law of the base (c_DS fixed at 0) fit worse.
  opt.fit = {"e", "kd"};
  const tune::TuneResult r0 = tune::tuneModel(flights, base, opt);
  EXPECT_GT(r0.rmse_after_m, 1.2 * r.rmse_after_m);
}
