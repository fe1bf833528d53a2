// BallEkf: convergence, NEES/NIS consistency against chi-square bounds, gating of injected
// outliers, bounce handling, re-filtering on a spin change, spin as state, invalid input.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "topspin/estimation/ekf.h"
#include "topspin/physics/propagator.h"

using namespace topspin;
using estimation::BallEkf;
using estimation::EkfConfig;
using estimation::UpdateResult;

namespace {

struct Flight {
  std::vector<physics::BallState> truth;  // true state at each observation time
  std::vector<Eigen::Vector3d> z;         // measured positions
  int bounce_index = -1;                  // first sample after the bounce
};

/// A shot from the opponent's side toward the robot, sampled at `rate` Hz with noise σ.
Flight makeFlight(const physics::Model& model, const physics::BallState& s0, double rate,
                  double sigma, double duration, std::mt19937_64& rng) {
  physics::Propagator prop(model);
  std::vector<double> times;
  for (double t = s0.t; t < s0.t + duration; t += 1.0 / rate) times.push_back(t);
  Flight f;
  f.truth = prop.statesAt(s0, times, 0.001);
  std::normal_distribution<double> n(0.0, sigma);
  for (size_t i = 0; i < f.truth.size(); ++i) {
    f.z.push_back(f.truth[i].p + Eigen::Vector3d(n(rng), n(rng), n(rng)));
    if (f.bounce_index < 0 && i > 0 && f.truth[i].v.z() > 0 && f.truth[i - 1].v.z() < 0)
      f.bounce_index = static_cast<int>(i);
  }
  return f;
}

physics::BallState randomShot(std::mt19937_64& rng, double spin) {
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  physics::BallState s;
  s.p = Eigen::Vector3d(1.3 + 0.1 * U(rng), 0.3 * U(rng), 0.30 + 0.05 * U(rng));
  s.v = Eigen::Vector3d(-5.0 + 0.5 * U(rng), 0.3 * U(rng), 1.2 + 0.3 * U(rng));
  s.w = Eigen::Vector3d(30 * U(rng), -spin + 30 * U(rng), 30 * U(rng));
  return s;
}

}  // namespace

TEST(BallEkf, ConvergesOnANoisyFlightWithSpinGiven) {
  const physics::Model model = physics::preset("topspin");
  std::mt19937_64 rng(7);
  const physics::BallState s0 = randomShot(rng, 150.0);
  const Flight f = makeFlight(model, s0, 150.0, 0.002, 0.35, rng);
  EkfConfig cfg;
  BallEkf ekf(model, cfg);
  ekf.setSpin(s0.w, Eigen::Matrix3d::Identity());
  const Eigen::Matrix3d R = Eigen::Matrix3d::Identity() * 0.002 * 0.002;
  EXPECT_EQ(ekf.addObservation(f.truth[0].t, f.z[0], R), UpdateResult::kInitialized);
  for (size_t i = 1; i < f.z.size(); ++i) ekf.addObservation(f.truth[i].t, f.z[i], R);
  const physics::BallState e = ekf.state();
  EXPECT_LT((e.p - f.truth.back().p).norm(), 0.004);
  EXPECT_LT((e.v - f.truth.back().v).norm(), 0.12);
  EXPECT_EQ((e.w - s0.w).norm(), 0.0);  // spin is an input here
}

TEST(BallEkf, NeesAndNisWithinChiSquareBounds) {
  // 50 flights; at fixed steps the mean NEES (6 dof) and NIS (3 dof) over the runs must lie in
  // the two-sided 99 % chi-square interval (normal approximation, N runs).
  const physics::Model model = physics::preset("topspin");
  std::mt19937_64 rng(11);
  EkfConfig cfg;
  cfg.accel_noise = 0.002;  // the simulated flight has no process noise: Q only for round-off
  const double sigma = 0.002;
  const Eigen::Matrix3d R = Eigen::Matrix3d::Identity() * sigma * sigma;
  const int runs = 50;
  const std::vector<int> steps = {15, 30, 45};
  std::vector<double> nees(steps.size(), 0.0), nis(steps.size(), 0.0);
  for (int r = 0; r < runs; ++r) {
    const physics::BallState s0 = randomShot(rng, 100.0);
    const Flight f = makeFlight(model, s0, 150.0, sigma, 0.32, rng);
    ASSERT_TRUE(f.bounce_index < 0 || f.bounce_index > steps.back());
    BallEkf ekf(model, cfg);
    ekf.setSpin(s0.w, Eigen::Matrix3d::Zero());
    for (int i = 0; i <= steps.back(); ++i) {
      ekf.addObservation(f.truth[i].t, f.z[i], R);
      for (size_t k = 0; k < steps.size(); ++k) {
        if (i != steps[k]) continue;
        Eigen::Matrix<double, 6, 1> err;
        err << ekf.state().p - f.truth[i].p, ekf.state().v - f.truth[i].v;
        const Eigen::Matrix<double, 6, 6> P = ekf.covariance().topLeftCorner<6, 6>();
        nees[k] += err.dot(P.ldlt().solve(err)) / runs;
        nis[k] += ekf.lastNis() / runs;
      }
    }
  }
  auto bounds = [&](int dof) {
    const double n = runs * dof, z = 2.576;
    return std::make_pair((n - z * std::sqrt(2 * n)) / runs, (n + z * std::sqrt(2 * n)) / runs);
  };
  for (size_t k = 0; k < steps.size(); ++k) {
    const auto b6 = bounds(6), b3 = bounds(3);
    EXPECT_GT(nees[k], b6.first) << "step " << steps[k];
    EXPECT_LT(nees[k], b6.second) << "step " << steps[k];
    EXPECT_GT(nis[k], b3.first) << "step " << steps[k];
    EXPECT_LT(nis[k], b3.second) << "step " << steps[k];
  }
}

TEST(BallEkf, GatesInjectedOutliers) {
  const physics::Model model = physics::preset("topspin");
  std::mt19937_64 rng(23);
  const physics::BallState s0 = randomShot(rng, 120.0);
  Flight f = makeFlight(model, s0, 150.0, 0.002, 0.3, rng);
  // Outliers at random (seeded) frames after the filter has settled, of random size 5-30 cm.
  std::uniform_int_distribution<int> frame(10, static_cast<int>(f.z.size()) - 1);
  std::uniform_real_distribution<double> size(0.05, 0.30);
  std::vector<bool> outlier(f.z.size(), false);
  for (int k = 0; k < 4; ++k) {
    int i = frame(rng);
    while (outlier[i] || (i > 0 && outlier[i - 1])) i = frame(rng);
    outlier[i] = true;
    Eigen::Vector3d d(size(rng), size(rng), size(rng));
    f.z[i] += d;
  }
  BallEkf ekf(model, EkfConfig{});
  ekf.setSpin(s0.w, Eigen::Matrix3d::Zero());
  const Eigen::Matrix3d R = Eigen::Matrix3d::Identity() * 0.002 * 0.002;
  int gated_outliers = 0, gated_good = 0;
  for (size_t i = 0; i < f.z.size(); ++i) {
    const UpdateResult r = ekf.addObservation(f.truth[i].t, f.z[i], R);
    if (r == UpdateResult::kGated) (outlier[i] ? gated_outliers : gated_good)++;
  }
  EXPECT_EQ(gated_outliers, 4);
  EXPECT_LE(gated_good, 1);
  EXPECT_EQ(ekf.trajectoryId(), 0);
  EXPECT_LT((ekf.state().p - f.truth.back().p).norm(), 0.005);
}

TEST(BallEkf, FollowsTheBallAcrossABounce) {
  const physics::Model model = physics::preset("topspin");
  std::mt19937_64 rng(5);
  const physics::BallState s0 = randomShot(rng, 100.0);
  const Flight f = makeFlight(model, s0, 150.0, 0.002, 0.55, rng);
  ASSERT_GT(f.bounce_index, 0);
  ASSERT_LT(f.bounce_index + 10, static_cast<int>(f.z.size()));
  BallEkf ekf(model, EkfConfig{});
  ekf.setSpin(s0.w, Eigen::Matrix3d::Zero());
  const Eigen::Matrix3d R = Eigen::Matrix3d::Identity() * 0.002 * 0.002;
  int bounce_results = 0, gated = 0;
  for (size_t i = 0; i < f.z.size(); ++i) {
    const UpdateResult r = ekf.addObservation(f.truth[i].t, f.z[i], R);
    if (r == UpdateResult::kBounce) {
      ++bounce_results;
      EXPECT_NEAR(static_cast<int>(i), f.bounce_index, 1);  // contact between two frames
    }
    if (r == UpdateResult::kGated) ++gated;
  }
  EXPECT_EQ(bounce_results, 1);
  EXPECT_EQ(ekf.bounces(), 1);
  EXPECT_EQ(gated, 0);
  EXPECT_EQ(ekf.trajectoryId(), 0);
  EXPECT_LT((ekf.state().v - f.truth.back().v).norm(), 0.15);
}

TEST(BallEkf, RefiltersTheFlightWhenTheSpinChanges) {
  const physics::Model model = physics::preset("topspin");
  std::mt19937_64 rng(3);
  const physics::BallState s0 = randomShot(rng, 250.0);
  const Flight f = makeFlight(model, s0, 150.0, 0.001, 0.3, rng);
  const Eigen::Matrix3d R = Eigen::Matrix3d::Identity() * 0.001 * 0.001;
  EkfConfig cfg;
  cfg.accel_noise = 0.05;
  BallEkf late(model, cfg), fresh(model, cfg);
  fresh.setSpin(s0.w, Eigen::Matrix3d::Zero());
  for (size_t i = 0; i < f.z.size(); ++i) {
    late.addObservation(f.truth[i].t, f.z[i], R);
    fresh.addObservation(f.truth[i].t, f.z[i], R);
  }
  const double err_before = (late.state().v - f.truth.back().v).norm();
  late.setSpin(s0.w, Eigen::Matrix3d::Zero());  // re-filters with the new spin
  const double err_after = (late.state().v - f.truth.back().v).norm();
  EXPECT_LT(err_after, 0.5 * err_before);
  EXPECT_LT((late.state().p - fresh.state().p).norm(), 1e-9);
  EXPECT_LT((late.state().v - fresh.state().v).norm(), 1e-9);
}

TEST(BallEkf, EstimatesSpinAsState) {
  const physics::Model model = physics::preset("topspin");
  std::mt19937_64 rng(17);
  physics::BallState s0 = randomShot(rng, 0.0);
  s0.w = Eigen::Vector3d(0.0, -250.0, 0.0);  // strong topspin
  const Flight f = makeFlight(model, s0, 150.0, 0.001, 0.3, rng);
  EkfConfig cfg;
  cfg.spin_as_state = true;
  cfg.accel_noise = 0.05;
  cfg.spin_noise = 1.0;
  BallEkf ekf(model, cfg);
  const Eigen::Matrix3d R = Eigen::Matrix3d::Identity() * 0.001 * 0.001;
  for (size_t i = 0; i < f.z.size(); ++i) ekf.addObservation(f.truth[i].t, f.z[i], R);
  const double sigma_wy = std::sqrt(ekf.covariance()(estimation::kWy, estimation::kWy));
  EXPECT_NEAR(ekf.state().w.y(), -250.0, 60.0);
  EXPECT_LT(sigma_wy, 60.0);
  EXPECT_LT(std::abs(ekf.state().w.y() + 250.0), 4.0 * sigma_wy);
}

TEST(BallEkf, RejectsInvalidInputAndChangesNothing) {
  const physics::Model model = physics::preset("topspin");
  BallEkf ekf(model, EkfConfig{});
  const Eigen::Matrix3d R = Eigen::Matrix3d::Identity() * 1e-6;
  const double nan = std::nan("");
  EXPECT_EQ(ekf.addObservation(nan, Eigen::Vector3d::Zero(), R), UpdateResult::kInvalid);
  EXPECT_FALSE(ekf.initialized());
  ASSERT_EQ(ekf.addObservation(0.0, Eigen::Vector3d(1, 0, 0.3), R), UpdateResult::kInitialized);
  ASSERT_EQ(ekf.addObservation(0.01, Eigen::Vector3d(0.95, 0, 0.31), R), UpdateResult::kAccepted);
  const physics::BallState before = ekf.state();
  const auto P = ekf.covariance();
  EXPECT_EQ(ekf.addObservation(0.01, Eigen::Vector3d(0.9, 0, 0.3), R), UpdateResult::kInvalid);
  EXPECT_EQ(ekf.addObservation(0.005, Eigen::Vector3d(0.9, 0, 0.3), R), UpdateResult::kInvalid);
  EXPECT_EQ(ekf.addObservation(0.02, Eigen::Vector3d(nan, 0, 0.3), R), UpdateResult::kInvalid);
  EXPECT_EQ(ekf.addObservation(0.02, Eigen::Vector3d(0.9, 0, 0.3), -R), UpdateResult::kInvalid);
  EXPECT_EQ(ekf.state().t, before.t);
  EXPECT_EQ((ekf.state().p - before.p).norm(), 0.0);
  EXPECT_EQ((ekf.covariance() - P).norm(), 0.0);
}

TEST(BallEkf, RestartsAfterAGap) {
  const physics::Model model = physics::preset("topspin");
  BallEkf ekf(model, EkfConfig{});
  const Eigen::Matrix3d R = Eigen::Matrix3d::Identity() * 1e-6;
  ekf.addObservation(0.0, Eigen::Vector3d(1, 0, 0.3), R);
  EXPECT_EQ(ekf.addObservation(0.5, Eigen::Vector3d(1, 0, 0.3), R), UpdateResult::kRestarted);
  EXPECT_EQ(ekf.trajectoryId(), 1);
}
