// predict(): bounce and hit against the simulator's truth, the linearised hit covariance
// against Monte Carlo, the off-table case, the height plane, and bad requests.
#include <gtest/gtest.h>

#include <random>

#include <Eigen/Cholesky>

#include "topspin/estimation/flight_dynamics.h"
#include "topspin/estimation/predictor.h"
#include "topspin/sim/scene.h"

using namespace topspin;
using estimation::PredictionRequest;
using estimation::StateCovariance;

namespace {
physics::BallState lob() {
  physics::BallState s;
  s.p = Eigen::Vector3d(1.2, 0.1, 0.35);
  s.v = Eigen::Vector3d(-5.2, -0.2, 1.0);
  s.w = Eigen::Vector3d(20.0, -150.0, 30.0);
  return s;
}
}  // namespace

TEST(Predictor, TemplatedDynamicsEqualThePropagator) {
  const physics::Model model = physics::preset("topspin");
  physics::Propagator prop(model);
  const auto c = estimation::dynamicsConstants(model.flight);
  const physics::BallState s = lob();
  const physics::BallState n = prop.rk4Step(s, 0.004);
  const estimation::State9 x = estimation::flow(c, estimation::toState9(s), 0.004, 0.01);
  EXPECT_LT((x - estimation::toState9(n)).norm(), 1e-12);
  // The automatic STM against central differences.
  estimation::Matrix9 F;
  estimation::flow(c, estimation::toState9(s), 0.1, 0.01, &F);
  for (int k = 0; k < 9; ++k) {
    estimation::State9 a = estimation::toState9(s), b = a;
    const double h = 1e-5 * std::max(1.0, std::abs(a[k]));
    a[k] += h;
    b[k] -= h;
    const estimation::State9 col =
        (estimation::flow(c, a, 0.1, 0.01) - estimation::flow(c, b, 0.1, 0.01)) / (2 * h);
    EXPECT_LT((col - F.col(k)).norm(), 1e-6 * std::max(1.0, col.norm())) << "column " << k;
  }
}

TEST(Predictor, MatchesTheSimulatorsBounceAndHit) {
  const physics::Model model = physics::preset("topspin");
  const sim::ShotTruth truth = sim::flyShot("a", lob(), model);
  ASSERT_TRUE(truth.has_bounce && truth.has_hit);
  PredictionRequest req;
  req.integration_dt = 0.002;
  const auto pred = estimation::predict(model, lob(), StateCovariance::Zero(), req);
  ASSERT_TRUE(pred.ok) << pred.message;
  ASSERT_TRUE(pred.has_bounce && pred.has_hit);
  EXPECT_TRUE(pred.bounce_on_table);
  EXPECT_LT((pred.bounce.p - truth.bounce.before.p).norm(), 1e-6);
  EXPECT_NEAR(pred.bounce.t, truth.bounce.before.t, 1e-7);
  EXPECT_LT((pred.hit.p - truth.hit.before.p).norm(), 1e-6);
  EXPECT_NEAR(pred.hit.p.x(), -1.37, 1e-7);
  ASSERT_GE(pred.arc.size(), 3u);
  EXPECT_NEAR(pred.arc.back().t, pred.hit.t, 1e-12);
}

TEST(Predictor, LinearisedHitCovarianceAgreesWithMonteCarlo) {
  const physics::Model model = physics::preset("topspin");
  std::mt19937_64 rng(99);
  // A random (seeded) covariance of the size an EKF gives after ~20 frames.
  std::uniform_real_distribution<double> U(0.5, 1.5);
  Eigen::Matrix<double, 9, 1> sd;
  sd << 0.002 * U(rng), 0.002 * U(rng), 0.002 * U(rng), 0.05 * U(rng), 0.05 * U(rng),
      0.05 * U(rng), 10 * U(rng), 10 * U(rng), 10 * U(rng);
  StateCovariance P = sd.cwiseAbs2().asDiagonal();
  P(estimation::kPx, estimation::kVx) = P(estimation::kVx, estimation::kPx) =
      0.5 * sd[0] * sd[3];
  PredictionRequest req;
  const auto pred = estimation::predict(model, lob(), P, req);
  ASSERT_TRUE(pred.ok && pred.has_hit && pred.has_bounce);
  const Eigen::Matrix<double, 9, 9> L = P.llt().matrixL();
  std::normal_distribution<double> n(0.0, 1.0);
  const int samples = 400;
  std::vector<Eigen::Vector3d> hits, bounces;
  PredictionRequest quick = req;
  quick.with_covariance = false;
  for (int i = 0; i < samples; ++i) {
    Eigen::Matrix<double, 9, 1> e;
    for (int k = 0; k < 9; ++k) e[k] = n(rng);
    const estimation::State9 x = estimation::toState9(lob()) + L * e;
    const auto p = estimation::predict(model, estimation::fromState9(x, 0.0), P, quick);
    ASSERT_TRUE(p.has_hit && p.has_bounce);
    hits.push_back(p.hit.p);
    bounces.push_back(p.bounce.p);
  }
  auto sampleCov = [](const std::vector<Eigen::Vector3d>& v) {
    Eigen::Vector3d m = Eigen::Vector3d::Zero();
    for (const auto& x : v) m += x / v.size();
    Eigen::Matrix3d C = Eigen::Matrix3d::Zero();
    for (const auto& x : v) C += (x - m) * (x - m).transpose() / (v.size() - 1);
    return C;
  };
  const Eigen::Matrix3d Ch = sampleCov(hits), Cb = sampleCov(bounces);
  // The hit lies on x = -1.37: no spread in x; y and z spread within 20 % (σ ratio).
  EXPECT_LT(pred.hit_cov(0, 0), 1e-12);
  for (int k : {1, 2}) {
    EXPECT_NEAR(std::sqrt(pred.hit_cov(k, k) / Ch(k, k)), 1.0, 0.2) << "hit axis " << k;
  }
  for (int k : {0, 1}) {
    EXPECT_NEAR(std::sqrt(pred.bounce_cov(k, k) / Cb(k, k)), 1.0, 0.2) << "bounce axis " << k;
  }
  EXPECT_GT(pred.hit_time_sigma, 0.0);
}

TEST(Predictor, ReportsAnOffTableBounceAndAHeightPlane) {
  const physics::Model model = physics::preset("topspin");
  physics::BallState s = lob();
  s.v = Eigen::Vector3d(-9.0, 0.0, 2.0);  // long: lands beyond the robot's end line
  PredictionRequest req;
  req.plane.enabled = false;
  auto pred = estimation::predict(model, s, StateCovariance::Zero(), req);
  ASSERT_TRUE(pred.ok);
  ASSERT_TRUE(pred.has_bounce);
  EXPECT_FALSE(pred.bounce_on_table);
  EXPECT_LT(pred.bounce.p.x(), -1.37);
  EXPECT_FALSE(pred.has_hit);

  req.plane.enabled = true;
  req.plane.axis = physics::HitPlane::Axis::kZ;
  req.plane.value = 0.25;
  pred = estimation::predict(model, lob(), StateCovariance::Zero(), req);
  ASSERT_TRUE(pred.ok && pred.has_hit && pred.has_bounce);
  EXPECT_NEAR(pred.hit.p.z(), 0.25, 1e-7);
  EXPECT_GT(pred.hit.t, pred.bounce.t);
  EXPECT_LT(pred.hit.v.z(), 0.0);
}

TEST(Predictor, RejectsBadRequests) {
  const physics::Model model = physics::preset("topspin");
  physics::BallState s = lob();
  s.v.x() = std::nan("");
  EXPECT_FALSE(estimation::predict(model, s, StateCovariance::Zero(), {}).ok);
  PredictionRequest req;
  req.horizon = -1;
  auto p = estimation::predict(model, lob(), StateCovariance::Zero(), req);
  EXPECT_FALSE(p.ok);
  EXPECT_FALSE(p.message.empty());
  req = PredictionRequest{};
  StateCovariance bad = StateCovariance::Zero();
  bad(0, 0) = std::nan("");
  EXPECT_FALSE(estimation::predict(model, lob(), bad, req).ok);
}
