// Cramér-Rao bound of a fit window: equals the closed form of a straight-line fit, orders the
// three cases (spin known <= spin with a prior <= spin without a prior), and our fit with the
// spin given reaches it (the spread of its predicted bounce over seeded noise draws).
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "topspin/estimation/cramer_rao.h"
#include "topspin/estimation/trajectory_fit.h"
#include "topspin/estimation/window_flow.h"
#include "topspin/physics/model.h"

using namespace topspin;
using namespace topspin::estimation;

namespace {

std::vector<double> frames(int n, double rate, double t0 = 0.2) {
  std::vector<double> t;
  for (int i = 0; i < n; ++i) t.push_back(t0 + i / rate);
  return t;
}

}  // namespace

TEST(CramerRao, StraightLineFitEqualsTheClosedForm) {
  physics::Model model = physics::preset("topspin");
  model.flight.gravity = 0.0;
  model.flight.drag = false;
  model.flight.magnus = false;
  model.flight.buoyancy = false;
  const double sigma = 0.003;
  std::mt19937_64 rng(5);
  std::uniform_int_distribution<int> N(8, 40);
  for (int trial = 0; trial < 4; ++trial) {
    const int n = N(rng);
    const std::vector<double> t = frames(n, 120.0);
    State9 x0;
    x0 << 1.0, 0.2, 0.6, -6.0, 0.5, 0.0, 0.0, 0.0, 0.0;
    const WindowInformation info = windowInformation(model, t, x0, sigma);
    // Per axis: I = [[n, Στ], [Στ, Στ²]] / σ², τ = t - t₀.
    double s1 = 0.0, s2 = 0.0;
    for (double ti : t) {
      s1 += ti - t.front();
      s2 += (ti - t.front()) * (ti - t.front());
    }
    for (int a = 0; a < 3; ++a) {
      EXPECT_NEAR(info.fisher(a, a), n / (sigma * sigma), 1e-6 * n / (sigma * sigma));
      EXPECT_NEAR(info.fisher(a, 3 + a), s1 / (sigma * sigma), 1e-6 * s1 / (sigma * sigma));
      EXPECT_NEAR(info.fisher(3 + a, 3 + a), s2 / (sigma * sigma), 1e-6 * s2 / (sigma * sigma));
    }
    // At the last sample: var p = σ² (1/n + (t_n - t̄)² / Σ(t - t̄)²), var v = σ² / Σ(t - t̄)².
    const double mean = t.front() + s1 / n, sxx = s2 - s1 * s1 / n;
    const double var_p = sigma * sigma * (1.0 / n + std::pow(t.back() - mean, 2) / sxx);
    const double var_v = sigma * sigma / sxx;
    const Matrix9 P = stateBound(info, true);
    for (int a = 0; a < 3; ++a) {
      EXPECT_NEAR(P(a, a), var_p, 1e-6 * var_p) << "n " << n;
      EXPECT_NEAR(P(3 + a, 3 + a), var_v, 1e-6 * var_v) << "n " << n;
    }
    EXPECT_NEAR(meanAbsoluteFloor(var_p), std::sqrt(2.0 * var_p / M_PI), 1e-15);
  }
}

TEST(CramerRao, KnownSpinBeatsAPriorWhichBeatsNoPrior) {
  const physics::Model model = physics::preset("zhang2014");
  State9 x0;
  x0 << 1.9, 0.1, 0.3, -7.0, 0.4, 0.8, 20.0, -90.0, 60.0;
  const std::vector<double> t = frames(18, 120.0);
  const WindowInformation info = windowInformation(model, t, x0, 0.005);
  EXPECT_EQ(info.bounces, 0);
  PredictionRequest req;
  req.integration_dt = 0.005;
  const Eigen::Matrix3d prior = Eigen::Matrix3d::Identity() / (80.0 * 80.0);
  const Prediction known = predictionBound(model, info, stateBound(info, true), req);
  const Prediction with_prior = predictionBound(model, info, stateBound(info, false, prior), req);
  const Prediction no_prior = predictionBound(model, info, stateBound(info, false), req);
  ASSERT_TRUE(known.has_bounce && with_prior.has_bounce && no_prior.has_bounce);
  for (int a = 0; a < 2; ++a) {
    EXPECT_GT(known.bounce_cov(a, a), 0.0);
    EXPECT_LT(known.bounce_cov(a, a), with_prior.bounce_cov(a, a));
    EXPECT_LT(with_prior.bounce_cov(a, a), no_prior.bounce_cov(a, a));
  }
}

TEST(CramerRao, OurFitWithTheSpinGivenReachesTheBound) {
  const physics::Model model = physics::preset("zhang2014");
  const double sigma = 0.005;
  State9 x0;
  x0 << 1.9, -0.1, 0.35, -7.5, 0.3, 0.6, 30.0, 80.0, -100.0;
  const std::vector<double> t = frames(20, 120.0);
  const WindowInformation info = windowInformation(model, t, x0, sigma);
  PredictionRequest req;
  req.integration_dt = 0.005;
  const Prediction bound = predictionBound(model, info, stateBound(info, true), req);
  ASSERT_TRUE(bound.has_bounce);
  // The noise-free window and the true bounce point.
  WindowFlow flow(model, 0.005);
  flow.ensure(model, t, x0, false);
  std::mt19937_64 rng(17);
  std::normal_distribution<double> n(0.0, sigma);
  TrajectoryFitConfig cfg;
  cfg.noise_sigma = sigma;
  cfg.estimate_spin = false;
  cfg.spin_prior = x0.tail<3>();
  const int draws = 40;
  Eigen::Vector2d sum = Eigen::Vector2d::Zero(), sum2 = Eigen::Vector2d::Zero();
  for (int d = 0; d < draws; ++d) {
    Observations obs;
    for (size_t i = 0; i < t.size(); ++i) {
      obs.t.push_back(t[i]);
      obs.p.push_back(flow.position(i) + Eigen::Vector3d(n(rng), n(rng), n(rng)));
    }
    const TrajectoryEstimate e = fitTrajectory(obs, model, cfg);
    ASSERT_TRUE(e.ok) << e.message;
    PredictionRequest r = req;
    r.with_covariance = false;
    const Prediction p = predict(model, e.state, StateCovariance::Zero(), r);
    ASSERT_TRUE(p.has_bounce);
    const Eigen::Vector2d err = (p.bounce.p - bound.bounce.p).head<2>();
    sum += err;
    sum2 += err.cwiseProduct(err);
  }
  for (int a = 0; a < 2; ++a) {
    const double var = sum2[a] / draws - std::pow(sum[a] / draws, 2);
    const double ratio = var / bound.bounce_cov(a, a);
    // 40 draws: the sample variance is within about ±45 % of the true one (2 σ).
    EXPECT_GT(ratio, 0.55) << "axis " << a << ": an estimator cannot beat the bound";
    EXPECT_LT(ratio, 1.6) << "axis " << a << ": the fit is far from efficient";
  }
}
