// Unit tests of the audit's statistics and model extensions.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include <Eigen/Geometry>

#include "topspin/audit/extension.h"
#include "topspin/audit/fit.h"
#include "topspin/audit/hidden_effect.h"
#include "topspin/audit/stats.h"
#include "topspin/physics/propagator.h"
#include "topspin/sim/effects.h"

namespace topspin {
namespace {

TEST(AuditStats, NoiseEstimateRecoversARandomSigma) {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> U(0.0005, 0.005);
  const double sigma = U(rng);
  audit::ExperimentConfig cfg;
  cfg.shots = 10;
  cfg.noise_sigma = sigma;
  const auto data = audit::simulateExperiment(audit::experimentBase(), cfg);
  EXPECT_NEAR(audit::estimateNoise(data), sigma, 0.12 * sigma);
}

TEST(AuditStats, WilcoxonSeparatesShiftFromSymmetry) {
  std::mt19937_64 rng(11);
  std::normal_distribution<double> N(0.0, 1.0);
  std::vector<double> sym, shifted;
  for (int i = 0; i < 30; ++i) {
    sym.push_back(N(rng));
    shifted.push_back(N(rng) + 1.0);
  }
  EXPECT_GT(audit::wilcoxonGreater(sym), 0.01);
  EXPECT_LT(audit::wilcoxonGreater(shifted), 1e-3);
  std::vector<double> neg = shifted;
  for (double& x : neg) x = -x;
  EXPECT_GT(audit::wilcoxonGreater(neg), 0.99);
  EXPECT_EQ(audit::wilcoxonGreater({1.0, 2.0}), 1.0);  // too few values
}

// The exact signed-rank tail against brute-force enumeration of the 2^n sign patterns
// (seeded random magnitudes, some tied, random signs), and its far tail: all n positive
// has probability 2^-n exactly.
TEST(AuditStats, WilcoxonIsExactForSmallSamples) {
  std::mt19937_64 rng(23);
  std::uniform_int_distribution<int> mag(1, 9);  // few distinct magnitudes: ties
  std::bernoulli_distribution pos(0.7);
  for (int rep = 0; rep < 5; ++rep) {
    const int n = 8 + rep;
    std::vector<double> d;
    for (int i = 0; i < n; ++i) d.push_back((pos(rng) ? 1.0 : -1.0) * mag(rng));
    // Mid-ranks of |d| and the observed W+.
    std::vector<double> r(static_cast<size_t>(n));
    for (int i = 0; i < n; ++i) {
      double less = 0, equal = 0;
      for (int j = 0; j < n; ++j) {
        if (std::abs(d[j]) < std::abs(d[i])) ++less;
        if (std::abs(d[j]) == std::abs(d[i])) ++equal;
      }
      r[static_cast<size_t>(i)] = less + 0.5 * (equal + 1.0);
    }
    double w = 0;
    for (int i = 0; i < n; ++i)
      if (d[static_cast<size_t>(i)] > 0) w += r[static_cast<size_t>(i)];
    int at_least = 0;
    for (int m = 0; m < (1 << n); ++m) {
      double s = 0;
      for (int i = 0; i < n; ++i)
        if (m & (1 << i)) s += r[static_cast<size_t>(i)];
      if (s >= w - 1e-9) ++at_least;
    }
    EXPECT_NEAR(audit::wilcoxonGreater(d), at_least / static_cast<double>(1 << n), 1e-12)
        << "n " << n;
  }
  std::vector<double> all_up;
  for (int i = 0; i < 20; ++i) all_up.push_back(0.1 + i);
  EXPECT_NEAR(audit::wilcoxonGreater(all_up), std::ldexp(1.0, -20), 1e-18);
}

// Above kWilcoxonExactMax the normal approximation takes over; at a moderate tail the two
// agree, so the switch is not a step in the p-value.
TEST(AuditStats, WilcoxonNormalApproximationMatchesTheExactTailAtTheSwitch) {
  std::mt19937_64 rng(29);
  std::normal_distribution<double> N(0.15, 1.0);
  std::vector<double> d;
  for (std::size_t i = 0; i < audit::kWilcoxonExactMax + 1; ++i) d.push_back(N(rng));
  const double p_normal = audit::wilcoxonGreater(d);
  d.pop_back();
  const double p_exact = audit::wilcoxonGreater(d);
  ASSERT_GT(p_exact, 1e-4);
  ASSERT_LT(p_exact, 0.2);
  EXPECT_NEAR(p_normal / p_exact, 1.0, 0.3);
}

TEST(AuditStats, Lag1AutocorrelationOfWhiteAndSmoothSeries) {
  std::mt19937_64 rng(3);
  std::normal_distribution<double> N(0.0, 1.0);
  std::vector<double> white, smooth;
  for (int i = 0; i < 2000; ++i) {
    white.push_back(N(rng));
    smooth.push_back(std::sin(i * 0.05));
  }
  EXPECT_LT(std::abs(audit::lag1Autocorrelation({white})), 0.08);
  EXPECT_GT(audit::lag1Autocorrelation({smooth}), 0.95);
}

TEST(AuditStats, BounceDetectionFindsTheSimulatedBounce) {
  physics::Model m = audit::experimentBase();
  sim::ShotConfig sc;
  sc.shots = 6;
  sc.serve_fraction = 0.0;
  sim::MeasurementConfig mc;
  for (const auto& s : sim::simulate(sc, mc, m)) {
    const int k = audit::detectBounce(s.measured.t, s.measured.p, 0.002);
    ASSERT_GE(k, 0) << s.truth.id;
    double tb;
    Eigen::Vector3d pb;
    ASSERT_TRUE(audit::measuredBouncePoint(s.measured.t, s.measured.p, k, &tb, &pb));
    EXPECT_NEAR(tb, s.truth.bounce.before.t, 0.006) << s.truth.id;
    EXPECT_LT((pb.head<2>() - s.truth.bounce.before.p.head<2>()).norm(), 0.03) << s.truth.id;
  }
}

TEST(AuditExtension, InitialParametersReproduceTheBaseModel) {
  audit::ModelSpec spec;
  spec.base = audit::experimentBase();
  for (const auto& e : sim::effectNames()) spec = spec.with(e);
  const auto th = spec.initialShared();
  ASSERT_EQ(static_cast<int>(th.size()), spec.sharedDim());
  const physics::Model m = spec.model(th.data());
  physics::BallState s;
  s.p = Eigen::Vector3d(1.8, 0.1, 0.3);
  s.v = Eigen::Vector3d(-9, 0.5, 1.0);
  s.w = Eigen::Vector3d(50, -300, 80);
  const std::vector<double> times = {0.1, 0.3, 0.5};
  const auto a = physics::Propagator(spec.base).statesAt(s, times);
  const auto b = physics::Propagator(m).statesAt(s, times);
  for (size_t k = 0; k < times.size(); ++k) EXPECT_LT((a[k].p - b[k].p).norm(), 1e-9);
}

TEST(AuditExtension, ParametersMapOntoTheSimulatorsEffects) {
  // A random size of each effect through the audit's parameters equals sim::applyEffect.
  std::mt19937_64 rng(8);
  std::uniform_real_distribution<double> U(0.05, 0.3);
  for (const auto& e : sim::effectNames()) {
    if (e == "wind" || e == "bounce_spin_friction") continue;  // own parameterisation below
    audit::ModelSpec spec;
    spec.base = audit::experimentBase();
    spec = spec.with(e);
    auto th = spec.initialShared();
    const double size = U(rng);
    th[1] = size;
    physics::Model want = spec.base;
    sim::applyEffect(&want, e, size);
    EXPECT_EQ(physics::modelToYaml(spec.model(th.data())), physics::modelToYaml(want)) << e;
  }
  audit::ModelSpec spec;
  spec.base = audit::experimentBase();
  spec = spec.with("wind");
  const std::vector<double> th = {0.93, 0.7, -0.4};
  EXPECT_NEAR(spec.model(th.data()).flight.wind.x(), 0.7, 1e-12);
  EXPECT_NEAR(spec.model(th.data()).flight.wind.y(), -0.4, 1e-12);
}

TEST(AuditExtension, LatentSpinOnlyWhenSpinIsUnknown) {
  audit::ModelSpec spec;
  spec.base = audit::experimentBase();
  spec.spin_known = false;
  EXPECT_FALSE(audit::effectApplicable(spec, "spin_decay"));
  const auto m = spec.with("magnus");
  EXPECT_TRUE(m.latentSpin());
  EXPECT_EQ(m.latentDim(), 9);
  EXPECT_EQ(m.sharedDim(), 1);
  EXPECT_TRUE(audit::effectApplicable(m, "spin_decay"));
  spec.spin_known = true;
  EXPECT_EQ(spec.with("magnus").sharedDim(), 2);
}

// The spin frame as shared parameters: θ = (rotation vector, signed scale) maps the measured
// spin by s R(r); `spin_scale` by s I; both start at the identity and leave the model's flight
// and bounce parameters alone. Seeded random rotation and scale.
TEST(AuditExtension, SpinMapIsTheFramesSimilarityAndStartsAtTheIdentity) {
  std::mt19937_64 rng(1515);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  audit::ModelSpec spec;
  spec.base = audit::experimentBase();
  spec.effects = {"drag"};
  EXPECT_FALSE(spec.mapsSpin());
  EXPECT_TRUE(audit::effectApplicable(spec, "spin_measurement_frame"));
  const audit::ModelSpec f = spec.with("spin_measurement_frame");
  ASSERT_TRUE(f.mapsSpin());
  EXPECT_FALSE(audit::effectApplicable(f, "spin_scale"));  // one spin map at most
  ASSERT_EQ(f.sharedDim(), spec.sharedDim() + 4);
  ASSERT_EQ(static_cast<int>(f.sharedNames().size()), f.sharedDim());
  std::vector<double> th = f.initialShared();
  EXPECT_LT((f.spinMap(th.data()) - Eigen::Matrix3d::Identity()).norm(), 1e-15);
  for (int trial = 0; trial < 5; ++trial) {
    const Eigen::Vector3d r(2.0 * U(rng), 2.0 * U(rng), 2.0 * U(rng));
    const double s = 1.5 * U(rng);
    const int o = f.offsetOf("spin_measurement_frame");
    for (int k = 0; k < 3; ++k) th[static_cast<size_t>(o + k)] = r[k];
    th[static_cast<size_t>(o + 3)] = s;
    th[1] = 0.1 * U(rng);  // drag
    const Eigen::Matrix3d want = s * Eigen::AngleAxisd(r.norm(), r.normalized()).toRotationMatrix();
    EXPECT_LT((f.spinMap(th.data()) - want).norm(), 1e-12);
    // The frame's entries do not reach the physics model.
    const std::vector<double> th_drag(th.begin(), th.begin() + spec.sharedDim());
    EXPECT_EQ(physics::modelToYaml(f.model(th.data())), physics::modelToYaml(spec.model(th_drag.data())));
  }
  const audit::ModelSpec sc = spec.with("spin_scale");
  std::vector<double> ts = sc.initialShared();
  EXPECT_LT((sc.spinMap(ts.data()) - Eigen::Matrix3d::Identity()).norm(), 1e-15);
  ts.back() = 0.7;
  EXPECT_LT((sc.spinMap(ts.data()) - 0.7 * Eigen::Matrix3d::Identity()).norm(), 1e-15);
  double lo, hi;
  sc.bounds(sc.sharedDim() - 1, &lo, &hi);
  EXPECT_EQ(lo, 0.0);  // a negative scale alone would be a sign convention: a frame
  // An unknown spin has no measured spin to map.
  audit::ModelSpec latent = spec;
  latent.spin_known = false;
  EXPECT_FALSE(audit::effectApplicable(latent, "spin_measurement_frame"));
}

TEST(AuditFit, LatentFitRecoversTheInitialState) {
  sim::ShotConfig sc;
  sc.shots = 4;
  sim::MeasurementConfig mc;
  const physics::Model m = audit::experimentBase();
  audit::ModelSpec spec;
  spec.base = m;
  for (const auto& s : sim::simulate(sc, mc, m)) {
    audit::FitData d;
    d.t = s.measured.t;
    d.p = s.measured.p;
    d.spin = s.measured.spin;
    d.bounce_index = audit::detectBounce(d.t, d.p, 0.002);
    audit::Latent x;
    const double ssr = audit::fitLatentProgressive(spec, spec.initialShared(), d, &x);
    EXPECT_NEAR(std::sqrt(ssr / d.size()), std::sqrt(3.0) * 0.002, 0.0008) << s.truth.id;
    EXPECT_LT((Eigen::Vector3d(x[0], x[1], x[2]) - s.truth.initial.p).norm(), 0.004);
    EXPECT_LT((Eigen::Vector3d(x[3], x[4], x[5]) - s.truth.initial.v).norm(), 0.08);
  }
}

}  // namespace
}  // namespace topspin

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
