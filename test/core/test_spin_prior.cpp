// The learnt spin prior (issue 8): recovered by tuning with latent spins from flights whose
// spins are drawn from a known (seeded random) Gaussian; its YAML block round trip and bad
// blocks; and our estimator honouring a full prior covariance when asked (off by default).
#include <cmath>
#include <random>

#include <Eigen/Dense>
#include <gtest/gtest.h>

#include "topspin/estimation/methods.h"
#include "topspin/physics/propagator.h"
#include "topspin/tune/spin_prior.h"
#include "topspin/tune/tune.h"

using namespace topspin;

namespace {

struct Drawn {
  std::vector<io::Trajectory> trajectories;
  std::vector<Eigen::Vector3d> spins;
};

/// n served balls toward -x with one bounce, spins ~ N(mean, diag(sd²)), 180 Hz, 1 mm noise.
Drawn flights(const physics::Model& m, int n, const Eigen::Vector3d& mean,
              const Eigen::Vector3d& sd, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::normal_distribution<double> g(0.0, 1.0);
  physics::Propagator prop(m);
  Drawn d;
  for (int i = 0; i < n; ++i) {
    physics::BallState s;
    s.p = Eigen::Vector3d(1.5, 0.3 * u(rng), 0.32 + 0.02 * u(rng));
    s.v = Eigen::Vector3d(-5.0 + 0.4 * u(rng), 0.3 * u(rng), 1.8 + 0.15 * u(rng));
    s.w = mean + Eigen::Vector3d(sd.x() * g(rng), sd.y() * g(rng), sd.z() * g(rng));
    std::vector<double> t;
    for (int k = 0; k < 120; ++k) t.push_back(k / 180.0);
    const auto st = prop.statesAt(s, t, 0.002);
    io::Trajectory tr;
    tr.id = "shot" + std::to_string(i);
    for (size_t k = 0; k < st.size() && st[k].p.x() > -1.9; ++k) {
      tr.t.push_back(t[k]);
      tr.p.push_back(st[k].p + 0.001 * Eigen::Vector3d(g(rng), g(rng), g(rng)));
    }
    d.trajectories.push_back(tr);
    d.spins.push_back(s.w);
  }
  return d;
}

}  // namespace

TEST(SpinPrior, TuningWithLatentSpinsRecoversTheSpinDistribution) {
  const physics::Model m = physics::preset("topspin");
  std::mt19937 rng(8812);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const Eigen::Vector3d mean(10 * (u(rng) - 0.5), -40 - 60 * u(rng), 20 * (u(rng) - 0.5));
  const Eigen::Vector3d sd(15 + 10 * u(rng), 50 + 40 * u(rng), 15 + 10 * u(rng));
  const int n = 24;
  const Drawn d = flights(m, n, mean, sd, 8813);
  tune::TuneOptions opt;
  opt.spin_known = false;
  opt.fit = {"e"};
  const tune::TuneResult r = tune::tuneModel(tune::segmentFlights(d.trajectories, m), m, opt);
  ASSERT_EQ(r.latents.size(), static_cast<size_t>(n));
  std::vector<Eigen::Vector3d> latent;
  for (const auto& x : r.latents) latent.emplace_back(x[6], x[7], x[8]);
  const tune::SpinPrior fitted = tune::learnSpinPrior(latent);
  const tune::SpinPrior drawn = tune::learnSpinPrior(d.spins);
  EXPECT_EQ(fitted.flights, n);
  for (int a = 0; a < 3; ++a) {
    // The mean within 3 standard errors of the drawn distribution (plus 5 rad/s for the
    // per-flight fit error), the spread within a factor 1.5 of the drawn sample's.
    EXPECT_NEAR(fitted.mean[a], mean[a], 3 * sd[a] / std::sqrt(n) + 5.0) << "axis " << a;
    const double s_fit = std::sqrt(fitted.covariance(a, a));
    const double s_drawn = std::sqrt(drawn.covariance(a, a));
    EXPECT_GT(s_fit, s_drawn / 1.5) << "axis " << a;
    EXPECT_LT(s_fit, s_drawn * 1.5) << "axis " << a;
  }
}

TEST(SpinPrior, YamlBlockRoundTripAndBadBlocks) {
  std::vector<Eigen::Vector3d> spins = {{10, -100, 5}, {-5, -60, 0}, {0, -150, -10}, {3, 20, 2}};
  const tune::SpinPrior p = tune::learnSpinPrior(spins, 5.0);
  // The floor: no eigenvalue below 5² (rad/s)².
  EXPECT_GE(Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(p.covariance).eigenvalues().minCoeff(),
            25.0 - 1e-9);
  const std::string model_yaml = physics::modelToYaml(physics::preset("topspin")) + "\n" +
                                 tune::spinPriorYaml(p);
  tune::SpinPrior q;
  ASSERT_TRUE(tune::readSpinPrior(model_yaml, "m.yaml", &q));
  EXPECT_LT((q.mean - p.mean).norm(), 1e-6);
  EXPECT_LT((q.covariance - p.covariance).norm(), 1e-6 * p.covariance.norm());
  EXPECT_EQ(q.flights, 4);
  // The model loader accepts the block.
  EXPECT_NO_THROW(physics::modelFromYaml(model_yaml, "m.yaml"));
  EXPECT_FALSE(tune::readSpinPrior(physics::modelToYaml(physics::preset("topspin")), "m", &q));
  for (const char* bad :
       {"spin_prior: {mean: [1, 2], covariance: [1, 0, 0, 0, 1, 0, 0, 0, 1]}",
        "spin_prior: {mean: [1, 2, 3], covariance: [1, 0, 0, 0, -1, 0, 0, 0, 1]}",
        "spin_prior: {mean: [1, 2, 3], covariance: [1, 0.5, 0, 0, 1, 0, 0, 0, 1]}",
        "spin_prior: {mean: [1, x, 3], covariance: [1, 0, 0, 0, 1, 0, 0, 0, 1]}",
        "spin_prior: {mean: [1, 2, 3], covariance: [1, 0, 0, 0, 1, 0, 0, 0, 1], sigma: 3}"}) {
    try {
      tune::readSpinPrior(bad, "bad.yaml", &q);
      ADD_FAILURE() << "accepted: " << bad;
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find("bad.yaml: spin_prior."), std::string::npos)
          << e.what();
    }
  }
  EXPECT_THROW(tune::learnSpinPrior({{1, 2, 3}, {1, 2, 3}}), std::invalid_argument);
}

TEST(SpinPrior, OurEstimatorUsesAFullPriorOnlyWhenAsked) {
  const physics::Model m = physics::preset("topspin");
  const Drawn d = flights(m, 1, Eigen::Vector3d(0, -120, 0), Eigen::Vector3d::Zero(), 77);
  estimation::Observations obs;
  for (size_t k = 0; k < 25; ++k) {  // a short window: the spin is weakly seen
    obs.t.push_back(d.trajectories[0].t[k]);
    obs.p.push_back(d.trajectories[0].p[k]);
  }
  estimation::MethodOptions o;
  o.noise_sigma = 0.001;
  const auto free_fit = estimation::estimateWith(obs, m, o);
  ASSERT_TRUE(free_fit.ok) << free_fit.message;
  // A tight prior far from the truth pulls the estimate to it; the default does not.
  std::mt19937 rng(78);
  const Eigen::Vector3d w0(0, 100 + 100 * std::uniform_real_distribution<double>(0, 1)(rng), 30);
  o.use_spin_prior = true;
  o.spin_prior_mean = w0;
  o.spin_prior_covariance = Eigen::Matrix3d::Identity() * 1.0;
  const auto tight = estimation::estimateWith(obs, m, o);
  ASSERT_TRUE(tight.ok) << tight.message;
  EXPECT_LT((tight.state.w - w0).norm(), 10.0);
  EXPECT_GT((free_fit.state.w - w0).norm(), 100.0);
}
