// The simulated scene: valid shots, camera-rate measurement with its faults, reproducibility.
#include <gtest/gtest.h>

#include <cmath>

#include "topspin/physics/model.h"
#include "topspin/sim/effects.h"
#include "topspin/sim/scene.h"

using namespace topspin;

TEST(Sim, ShotsAreValidAndReproducible) {
  const physics::Model m = physics::preset("topspin");
  sim::ShotConfig c;
  c.shots = 12;
  c.seed = 42;
  sim::MeasurementConfig meas;
  const auto a = sim::simulate(c, meas, m);
  const auto b = sim::simulate(c, meas, m);
  ASSERT_EQ(a.size(), 12u);
  for (size_t i = 0; i < a.size(); ++i) {
    const auto& t = a[i].truth;
    EXPECT_TRUE(t.has_bounce);
    EXPECT_TRUE(t.has_hit);
    EXPECT_LT(t.bounce.before.p.x(), 0.0);
    EXPECT_TRUE(m.table.onSurface(t.bounce.before.p.x(), t.bounce.before.p.y()));
    const double speed = t.initial.v.norm();
    EXPECT_GE(speed, c.speed_min);
    EXPECT_LE(speed, c.speed_max);
    EXPECT_LE(t.initial.w.norm(), c.spin_max);
    ASSERT_EQ(a[i].measured.size(), b[i].measured.size());
    EXPECT_EQ(a[i].measured.p.back(), b[i].measured.p.back());
  }
}

TEST(Sim, MeasurementNoiseRateAndDrops) {
  const physics::Model m = physics::preset("topspin");
  sim::ShotConfig c;
  c.shots = 6;
  sim::MeasurementConfig meas;
  meas.rate_hz = 200;
  meas.noise_sigma = 0.003;
  meas.drop_prob = 0.2;
  const auto shots = sim::simulate(c, meas, m);
  const physics::Propagator prop(m);
  double sum2 = 0;
  size_t n = 0, expected = 0;
  for (const auto& s : shots) {
    const auto truth = prop.statesAt(s.truth.initial, s.measured.t, 0.001);
    for (size_t i = 0; i < truth.size(); ++i) {
      sum2 += (s.measured.p[i] - truth[i].p).squaredNorm();
      ++n;
      // timestamps on the 200 Hz grid
      const double k = s.measured.t[i] * meas.rate_hz;
      EXPECT_NEAR(k, std::round(k), 1e-6);
    }
    expected += static_cast<size_t>(std::floor(s.measured.t.back() * meas.rate_hz)) + 1;
  }
  EXPECT_NEAR(std::sqrt(sum2 / (3.0 * n)), 0.003, 0.0004);
  const double kept = static_cast<double>(n) / expected;
  EXPECT_GT(kept, 0.72);
  EXPECT_LT(kept, 0.88);
}

TEST(Sim, OutliersAreGross) {
  const physics::Model m = physics::preset("topspin");
  sim::ShotConfig c;
  c.shots = 4;
  sim::MeasurementConfig meas;
  meas.noise_sigma = 0.0;
  meas.outlier_prob = 0.1;
  const auto shots = sim::simulate(c, meas, m);
  const physics::Propagator prop(m);
  size_t outliers = 0, n = 0;
  for (const auto& s : shots) {
    const auto truth = prop.statesAt(s.truth.initial, s.measured.t, 0.001);
    for (size_t i = 0; i < truth.size(); ++i, ++n)
      outliers += (s.measured.p[i] - truth[i].p).norm() > 0.01;
  }
  EXPECT_GT(outliers, n * 0.05);
  EXPECT_LT(outliers, n * 0.16);
}

TEST(Sim, EffectsChangeTheWorld) {
  for (const auto& name : sim::effectNames()) {
    physics::Model m = physics::preset("topspin");
    const std::string before = physics::modelToYaml(m);
    sim::applyEffect(&m, name, 0.5);
    EXPECT_NE(physics::modelToYaml(m), before) << name;
  }
  EXPECT_THROW(sim::parseEffects("gremlins=1"), std::invalid_argument);
  EXPECT_THROW(sim::parseEffects("wind"), std::invalid_argument);
  EXPECT_THROW(sim::parseEffects("wind=fast"), std::invalid_argument);
  EXPECT_EQ(sim::parseEffects("wind=1.5,magnus=0.2").size(), 2u);
}

TEST(Sim, BadConfigurationsAreRefused) {
  sim::ShotConfig c;
  c.speed_min = 10;
  c.speed_max = 5;
  EXPECT_NE(sim::validate(c), "");
  sim::MeasurementConfig meas;
  meas.rate_hz = 0;
  EXPECT_NE(sim::validate(meas), "");
  meas = sim::MeasurementConfig();
  meas.jitter_sigma = 0.01;  // more than a quarter frame at 150 Hz
  EXPECT_NE(sim::validate(meas), "");
}
