// Spin from brand tracks (001 section IV): RANSAC plane fit for the axis and the unwrapped
// angle rate on synthetic noisy tracks with random spins, axes, brand latitudes, missing frames
// and outliers; refusals (brand near the axis, never seen, inconsistent, aliased); fusion of
// two cameras; restart; bad input. Also the rendered two-head scene end to end.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>

#include "topspin/physics/propagator.h"
#include "topspin/sim/brand_scene.h"
#include "topspin/vision/brand_spin.h"

#include "brand_directions.h"

using namespace topspin;
using namespace topspin::vision;
using topspin::test::jitter;
using topspin::test::randomUnit;

namespace {

/// Brand direction at time t for spin w from direction d0 at t = 0.
Eigen::Vector3d brandAt(const Eigen::Vector3d& d0, const Eigen::Vector3d& w, double t) {
  return Eigen::AngleAxisd(w.norm() * t, w.normalized()) * d0;
}

struct Track {
  Eigen::Vector3d w, d0;
};

Track randomTrack(std::mt19937_64& rng, double rate_min, double rate_max, double min_lat_deg) {
  std::uniform_real_distribution<double> U(0, 1);
  Track tr;
  tr.w = randomUnit(rng) * (rate_min + (rate_max - rate_min) * U(rng));
  // Brand at an angle in [min_lat, 180 - min_lat] deg from the axis.
  const double ang = (min_lat_deg + (180 - 2 * min_lat_deg) * U(rng)) * M_PI / 180;
  const Eigen::Vector3d ax = tr.w.normalized(), perp = ax.unitOrthogonal();
  tr.d0 = Eigen::AngleAxisd(ang, ax.cross(perp).normalized()) * ax;
  tr.d0 = Eigen::AngleAxisd(2 * M_PI * U(rng), ax) * tr.d0;
  return tr;
}

Eigen::Vector3d perturbedPrior(const Eigen::Vector3d& w, std::mt19937_64& rng) {
  std::normal_distribution<double> g(0, 1);
  const Eigen::Vector3d axis =
      Eigen::AngleAxisd(15 * M_PI / 180 * g(rng), w.unitOrthogonal()) * w.normalized();
  return axis * w.norm() * (1 + 0.2 * g(rng));
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

}  // namespace

TEST(BrandSpin, NoisyTracksGiveRateAndAxis) {
  std::mt19937_64 rng(17);
  std::uniform_real_distribution<double> U(0, 1);
  const double T = 1 / 120.0;
  std::vector<double> rate_err, axis_err;
  int valid = 0, tracks = 80;
  for (int i = 0; i < tracks; ++i) {
    const Track tr = randomTrack(rng, 60, 600, 35);
    const Eigen::Vector3d prior = perturbedPrior(tr.w, rng);
    BrandSpinEstimator est;
    for (int k = 0; k < 10; ++k) {
      std::vector<BrandSample> s;
      if (U(rng) < 0.7) s.push_back({jitter(brandAt(tr.d0, tr.w, k * T), 1.0, rng), 0.6 + 0.4 * U(rng)});
      ASSERT_TRUE(est.addFrame(k * T, s));
    }
    const BrandSpinEstimate e = est.estimate(prior);
    if (!e.valid) continue;
    ++valid;
    rate_err.push_back(sim::rateErrorPct(e.w, tr.w));
    axis_err.push_back(sim::axisErrorDeg(e.w, tr.w));
    EXPECT_LT(rate_err.back(), 10.0) << "track " << i << " |w| " << tr.w.norm();
    EXPECT_LT(axis_err.back(), 15.0) << "track " << i;
    // The covariance is a real one: positive definite, rate error within 5 sigma.
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(e.cov);
    EXPECT_GT(es.eigenvalues().minCoeff(), 0.0);
    const double sig_rate = std::sqrt(e.axis.transpose() * e.cov * e.axis);
    EXPECT_LT(std::abs(e.w.norm() - tr.w.norm()), 5 * sig_rate + 1.0);
  }
  std::printf("valid %d of %d; rate error median %.2f %%, axis error median %.2f deg\n", valid,
              tracks, median(rate_err), median(axis_err));
  EXPECT_GE(valid, tracks * 7 / 10);
  EXPECT_LT(median(rate_err), 1.0);
  EXPECT_LT(median(axis_err), 3.0);
}

TEST(BrandSpin, Eq17AgreesWithTheSlopeAndOutliersAreRejected) {
  std::mt19937_64 rng(2);
  const Track tr = randomTrack(rng, 150, 250, 60);
  BrandSpinEstimator est;
  for (int k = 0; k < 12; ++k) {
    Eigen::Vector3d d = brandAt(tr.d0, tr.w, k / 120.0);
    if (k == 5) d = randomUnit(rng);  // a gross misread
    est.addFrame(k / 120.0, {{d, 0.9}});
  }
  const BrandSpinEstimate e = est.estimate(tr.w * 1.1);
  ASSERT_TRUE(e.valid) << e.reason;
  EXPECT_EQ(e.inliers, 11);
  EXPECT_NEAR(e.rate, tr.w.norm(), 1e-6 * tr.w.norm());
  EXPECT_NEAR(std::abs(e.rate_eq17), tr.w.norm(), 1e-6 * tr.w.norm());
  EXPECT_LT(sim::axisErrorDeg(e.w, tr.w), 1e-4);
}

TEST(BrandSpin, AliasedRateNeedsThePrior) {
  // 500 rad/s at 120 fps turns 4.17 rad per frame: the brand alone cannot tell +500 from -254.
  std::mt19937_64 rng(8);
  const Track tr = randomTrack(rng, 500, 500, 60);
  BrandSpinEstimator est;
  for (int k = 0; k < 10; ++k) est.addFrame(k / 120.0, {{brandAt(tr.d0, tr.w, k / 120.0), 0.9}});
  const BrandSpinEstimate alone = est.estimate();
  EXPECT_FALSE(alone.valid);
  EXPECT_NE(alone.reason.find("ambiguous"), std::string::npos) << alone.reason;
  const BrandSpinEstimate with = est.estimate(tr.w * 0.8);
  ASSERT_TRUE(with.valid) << with.reason;
  EXPECT_LT(sim::rateErrorPct(with.w, tr.w), 0.1);
  // Slow spin with a search range that excludes every alias: valid without a prior.
  BrandSpinConfig cfg;
  cfg.max_rate = 300;
  BrandSpinEstimator slow(cfg);
  const Track s = randomTrack(rng, 80, 80, 60);
  for (int k = 0; k < 10; ++k) slow.addFrame(k / 120.0, {{brandAt(s.d0, s.w, k / 120.0), 0.9}});
  const BrandSpinEstimate e = slow.estimate();
  ASSERT_TRUE(e.valid) << e.reason;
  EXPECT_LT(sim::rateErrorPct(e.w, s.w), 0.1);
}

TEST(BrandSpin, BrandNearTheAxisIsRefused) {
  std::mt19937_64 rng(5);
  for (int i = 0; i < 10; ++i) {
    const Eigen::Vector3d w = randomUnit(rng) * 200;
    const Eigen::Vector3d d0 =
        (Eigen::AngleAxisd(5 * M_PI / 180, w.unitOrthogonal()) * w.normalized());
    BrandSpinEstimator est;
    for (int k = 0; k < 15; ++k)
      est.addFrame(k / 120.0, {{jitter(brandAt(d0, w, k / 120.0), 0.5, rng), 0.9}});
    const BrandSpinEstimate e = est.estimate(w);
    EXPECT_FALSE(e.valid) << "a confident spin from a brand 5 deg off the axis";
    EXPECT_NE(e.reason, "");
  }
}

TEST(BrandSpin, NeverVisibleFallsBackToTheTrajectory) {
  BrandSpinEstimator est;
  for (int k = 0; k < 20; ++k) EXPECT_TRUE(est.addFrame(k / 120.0, {}));
  const BrandSpinEstimate e = est.estimate();
  EXPECT_FALSE(e.valid);
  EXPECT_EQ(e.reason, "brand not seen");
  const Eigen::Vector3d w_traj(0, -150, 20);
  const SpinChoice c = chooseSpin(e, w_traj, Eigen::Matrix3d::Identity() * 400);
  EXPECT_EQ(c.method, SpinMethod::kTrajectory);
  EXPECT_STREQ(toString(c.method), "TRAJECTORY");
  EXPECT_EQ(c.w, w_traj);
  EXPECT_NE(c.note.find("brand not seen"), std::string::npos);
  const SpinChoice none = chooseSpin(e, std::nullopt, Eigen::Matrix3d::Identity());
  EXPECT_EQ(none.method, SpinMethod::kNone);
  EXPECT_EQ(none.w, Eigen::Vector3d::Zero());
}

TEST(BrandSpin, InconsistentTrackIsRefused) {
  std::mt19937_64 rng(12);
  int confident = 0;
  for (int i = 0; i < 20; ++i) {
    BrandSpinEstimator est;
    for (int k = 0; k < 12; ++k) est.addFrame(k / 120.0, {{randomUnit(rng), 0.9}});
    if (est.estimate(randomUnit(rng) * 300).valid) ++confident;
  }
  EXPECT_EQ(confident, 0) << "random brand directions gave a spin";
}

TEST(BrandSpin, FusionWeighsByConfidence) {
  const Eigen::Vector3d a = Eigen::Vector3d::UnitX(), b = Eigen::Vector3d::UnitY();
  const auto f = fuseSamples(0.0, {{a, 0.9}, {b, 0.6}}, 0.5);
  ASSERT_TRUE(f.has_value());
  EXPECT_NEAR(std::atan2(f->dir.y(), f->dir.x()), std::atan2(0.6, 0.9), 1e-12);
  EXPECT_FALSE(fuseSamples(0.0, {{a, 0.3}}, 0.5).has_value());
  EXPECT_FALSE(fuseSamples(0.0, {{Eigen::Vector3d(std::nan(""), 0, 0), 0.9}}, 0.5).has_value());
}

TEST(BrandSpin, RestartAfterABounceAndBadInput) {
  std::mt19937_64 rng(4);
  const Track before = randomTrack(rng, 200, 300, 60), after = randomTrack(rng, 100, 150, 60);
  BrandSpinEstimator est;
  for (int k = 0; k < 10; ++k) est.addFrame(k / 120.0, {{brandAt(before.d0, before.w, k / 120.0), 0.9}});
  ASSERT_TRUE(est.estimate(before.w).valid);
  est.restart();
  EXPECT_FALSE(est.estimate(before.w).valid);
  for (int k = 10; k < 20; ++k)
    est.addFrame(k / 120.0, {{brandAt(after.d0, after.w, k / 120.0), 0.9}});
  const BrandSpinEstimate e = est.estimate(after.w * 1.2);
  ASSERT_TRUE(e.valid) << e.reason;
  EXPECT_LT(sim::rateErrorPct(e.w, after.w), 0.5);
  // Bad input changes nothing.
  const size_t n = est.track().size();
  EXPECT_FALSE(est.addFrame(0.05, {{Eigen::Vector3d::UnitX(), 0.9}})) << "time went backwards";
  EXPECT_FALSE(est.addFrame(std::nan(""), {}));
  EXPECT_FALSE(est.addFrame(1.0, {{Eigen::Vector3d(std::nan(""), 0, 0), 0.9}}));
  EXPECT_EQ(est.track().size(), n);
  BrandSpinConfig bad;
  bad.min_frames = 2;
  EXPECT_NE(bad.validate(), "");
}

TEST(BrandSpin, RenderedSceneEndToEnd) {
  // Two heads film 8 shots at 120 fps; at frame 10 every valid estimate must be right.
  const physics::Model model = physics::preset("topspin");
  const physics::Propagator prop(model);
  std::mt19937_64 rng(31);
  sim::BrandSceneConfig cfg;
  std::vector<double> rate_err, axis_err;
  for (int i = 0; i < 8; ++i) {
    physics::BallState s0;
    s0.p = Eigen::Vector3d(1.2, 0.2 * (i % 3 - 1), 0.3);
    s0.v = Eigen::Vector3d(-7, 0.3 * (i % 2 ? 1 : -1), 1.0);
    s0.w = randomUnit(rng) * (100 + 60 * i);
    std::vector<double> ts;
    for (int k = 0; k < 10; ++k) ts.push_back(k / cfg.rate_hz);
    const auto frames = sim::filmBrandSpin(cfg, prop.statesAt(s0, ts),
                                           Eigen::Quaterniond::UnitRandom(),
                                           perturbedPrior(s0.w, rng), rng);
    const auto& e = frames.back().estimate;
    if (!e.valid) continue;
    rate_err.push_back(sim::rateErrorPct(e.w, s0.w));
    axis_err.push_back(sim::axisErrorDeg(e.w, s0.w));
    EXPECT_LT(rate_err.back(), 10.0);
    EXPECT_LT(axis_err.back(), 15.0);
  }
  ASSERT_GE(rate_err.size(), 3u);
  EXPECT_LT(median(rate_err), 3.0);
  EXPECT_LT(median(axis_err), 5.0);
}

namespace {

/// A trajectory prior drawn from its own covariance: σ `sig_perp` across the direction `u`
/// (the velocity), `sig_par` along it (the flight barely sees that spin component).
struct Prior {
  Eigen::Vector3d w;
  Eigen::Matrix3d cov;
};
Prior trajectoryPrior(const Eigen::Vector3d& w, const Eigen::Vector3d& u, double sig_perp,
                      double sig_par, std::mt19937_64& rng) {
  std::normal_distribution<double> g(0, 1);
  Prior p;
  p.cov = sig_perp * sig_perp * Eigen::Matrix3d::Identity() +
          (sig_par * sig_par - sig_perp * sig_perp) * u * u.transpose();
  const Eigen::Matrix3d L = p.cov.llt().matrixL();
  p.w = w + L * Eigen::Vector3d(g(rng), g(rng), g(rng));
  return p;
}

bool confidentlyWrong(const BrandSpinEstimate& e, const Eigen::Vector3d& w) {
  return e.valid && (sim::rateErrorPct(e.w, w) > 20 || sim::axisErrorDeg(e.w, w) > 20);
}

}  // namespace

TEST(BrandSpin, AliasResolvedByATrajectoryPriorWithCovariance) {
  // 400-600 rad/s at 120 fps: above π/T, every rate has an alias r - 2π/T. A trajectory prior
  // that sees ω across the velocity to 60 rad/s (and not along it) picks the right one.
  std::mt19937_64 rng(23);
  int valid = 0, wrong = 0, wide_valid = 0, wide_wrong = 0;
  const int tracks = 40;
  for (int i = 0; i < tracks; ++i) {
    const Track tr = randomTrack(rng, 400, 600, 50);
    const Eigen::Vector3d u = randomUnit(rng);
    BrandSpinEstimator est;
    for (int k = 0; k < 10; ++k)
      est.addFrame(k / 120.0, {{jitter(brandAt(tr.d0, tr.w, k / 120.0), 1.0, rng), 0.9}});
    const Prior sharp = trajectoryPrior(tr.w, u, 60, 2000, rng);
    const BrandSpinEstimate e = est.estimate(sharp.w, sharp.cov);
    valid += e.valid;
    wrong += confidentlyWrong(e, tr.w);
    if (e.valid) {
      EXPECT_LT(sim::rateErrorPct(e.w, tr.w), 2.0) << "track " << i;
    }
    // A prior 600 rad/s wide cannot tell the aliases apart: refused, never guessed.
    const Prior wide = trajectoryPrior(tr.w, u, 600, 2000, rng);
    const BrandSpinEstimate ew = est.estimate(wide.w, wide.cov);
    wide_valid += ew.valid;
    wide_wrong += confidentlyWrong(ew, tr.w);
  }
  std::printf("sharp prior: valid %d of %d, wrong %d; wide prior: valid %d, wrong %d\n", valid,
              tracks, wrong, wide_valid, wide_wrong);
  EXPECT_GE(valid, tracks / 2);
  EXPECT_EQ(wrong, 0);
  EXPECT_EQ(wide_wrong, 0);
  EXPECT_LE(wide_valid, tracks / 10);
}

TEST(BrandSpin, EveryOtherFrameAliasNeedsASharpPrior) {
  // The brand read only on every other frame (one camera sees it each turn): the aliases are
  // 2π/(2T) = 377 rad/s apart, so 350 rad/s cannot be told from -27 without a sharp prior.
  std::mt19937_64 rng(41);
  int weak_valid = 0, weak_wrong = 0, sharp_valid = 0, sharp_wrong = 0;
  const int tracks = 20;
  for (int i = 0; i < tracks; ++i) {
    const Track tr = randomTrack(rng, 330, 370, 50);
    const Eigen::Vector3d u = randomUnit(rng);
    BrandSpinEstimator est;
    for (int k = 0; k < 14; ++k) {
      std::vector<BrandSample> s;
      if (k % 2 == 1) s.push_back({jitter(brandAt(tr.d0, tr.w, k / 120.0), 1.0, rng), 0.8});
      est.addFrame(k / 120.0, s);
    }
    const Prior weak = trajectoryPrior(tr.w, u, 250, 2000, rng);
    const BrandSpinEstimate ew = est.estimate(weak.w, weak.cov);
    weak_valid += ew.valid;
    weak_wrong += confidentlyWrong(ew, tr.w);
    const Prior sharp = trajectoryPrior(tr.w, u, 30, 2000, rng);
    const BrandSpinEstimate es = est.estimate(sharp.w, sharp.cov);
    sharp_valid += es.valid;
    sharp_wrong += confidentlyWrong(es, tr.w);
  }
  std::printf("every other frame: weak prior valid %d wrong %d, sharp prior valid %d wrong %d\n",
              weak_valid, weak_wrong, sharp_valid, sharp_wrong);
  EXPECT_EQ(weak_wrong, 0);
  EXPECT_EQ(sharp_wrong, 0);
  EXPECT_LE(weak_valid, tracks / 5);
  EXPECT_GE(sharp_valid, tracks / 2);
}

TEST(BrandSpin, ContradictingPriorAndShortArcAreRefused) {
  std::mt19937_64 rng(3);
  const Track tr = randomTrack(rng, 200, 200, 70);
  BrandSpinEstimator est;
  for (int k = 0; k < 10; ++k) est.addFrame(k / 120.0, {{brandAt(tr.d0, tr.w, k / 120.0), 0.9}});
  ASSERT_TRUE(est.estimate(tr.w, Eigen::Matrix3d::Identity() * 900).valid);
  // A sharp prior that says the opposite spin: neither alias agrees with it.
  const BrandSpinEstimate e = est.estimate(-tr.w, Eigen::Matrix3d::Identity() * 900);
  EXPECT_FALSE(e.valid);
  EXPECT_NE(e.reason.find("contradicts"), std::string::npos) << e.reason;
  // Four readings over 0.3 rad of the circle: the plane's tilt is loose.
  const Track slow = randomTrack(rng, 12, 12, 80);
  BrandSpinEstimator short_arc;
  for (int k = 0; k < 4; ++k)
    short_arc.addFrame(k / 120.0, {{jitter(brandAt(slow.d0, slow.w, k / 120.0), 1.0, rng), 0.9}});
  const BrandSpinEstimate s = short_arc.estimate(slow.w, Eigen::Matrix3d::Identity() * 900);
  EXPECT_FALSE(s.valid);
  EXPECT_TRUE(s.reason.find("arc too short") != std::string::npos ||
              s.reason.find("hardly moves") != std::string::npos)
      << s.reason;
}

TEST(BrandSpin, ConfidentlyWrongShareOnASeededBatchIsBounded) {
  // Random spins 60-600 rad/s about random axes, the brand anywhere on the ball, read in a
  // random half of the frames with 1.5 deg noise and 5 % of 6 deg readings; the prior drawn
  // from its own covariance (30-400 rad/s across a random velocity, 2000 along it).
  std::mt19937_64 rng(97);
  std::uniform_real_distribution<double> U(0, 1);
  const int tracks = 300;
  int valid = 0, wrong = 0;
  std::vector<double> rate_err, axis_err;
  for (int i = 0; i < tracks; ++i) {
    const Track tr = randomTrack(rng, 60, 600, 5);
    const Eigen::Vector3d u = randomUnit(rng);
    const Prior p = trajectoryPrior(tr.w, u, 30 + 370 * U(rng), 2000, rng);
    BrandSpinEstimator est;
    for (int k = 0; k < 10; ++k) {
      std::vector<BrandSample> s;
      if (U(rng) < 0.5)
        s.push_back({jitter(brandAt(tr.d0, tr.w, k / 120.0), U(rng) < 0.05 ? 6.0 : 1.5, rng),
                     0.55 + 0.45 * U(rng)});
      est.addFrame(k / 120.0, s);
    }
    const BrandSpinEstimate e = est.estimate(p.w, p.cov);
    if (!e.valid) continue;
    ++valid;
    wrong += confidentlyWrong(e, tr.w);
    rate_err.push_back(sim::rateErrorPct(e.w, tr.w));
    axis_err.push_back(sim::axisErrorDeg(e.w, tr.w));
  }
  std::printf("seeded batch: valid %d of %d, confidently wrong %d; rate median %.2f %%, axis "
              "median %.2f deg\n", valid, tracks, wrong, valid ? median(rate_err) : 0.0,
              valid ? median(axis_err) : 0.0);
  EXPECT_LE(wrong, tracks / 100) << "more than 1 % confidently wrong";
  EXPECT_GE(valid, tracks / 5);
  if (valid > 0) {
    EXPECT_LT(median(rate_err), 3.0);
    EXPECT_LT(median(axis_err), 5.0);
  }
}

TEST(BrandSpin, SceneRestartsTheTrackAtABounce) {
  // A ball falling onto the table bounces within the 12 frames: the track restarts there.
  const physics::Model model = physics::preset("topspin");
  const physics::Propagator prop(model);
  std::mt19937_64 rng(6);
  sim::BrandSceneConfig cfg;
  physics::BallState s0;
  s0.p = Eigen::Vector3d(0.3, 0.1, 0.12);
  s0.v = Eigen::Vector3d(-4.0, 0.0, -1.5);
  s0.w = Eigen::Vector3d(0, -200, 50);
  std::vector<double> ts;
  for (int k = 0; k < 12; ++k) ts.push_back(k / cfg.rate_hz);
  const std::vector<physics::BallState> truth = prop.statesAt(s0, ts);
  const auto frames =
      sim::filmBrandSpin(cfg, truth, Eigen::Quaterniond::UnitRandom(), s0.w, rng);
  int restarts = 0;
  size_t at = 0;
  for (size_t k = 0; k < frames.size(); ++k)
    if (frames[k].restarted) {
      ++restarts;
      at = k;
    }
  ASSERT_EQ(restarts, 1);
  EXPECT_LT(truth[at - 1].v.z(), 0.0);
  EXPECT_GT(truth[at].v.z(), 0.0);
  // After the restart the estimate counts only the frames since the bounce.
  // (each head's reading is its own point of the track when their triggers differ)
  EXPECT_LE(frames.back().estimate.frames,
            static_cast<int>(cfg.heads.size() * (frames.size() - at)));
  // Re-estimating from the stored samples reproduces the filmed estimate.
  const BrandSpinEstimate again = sim::reestimate(cfg.spin, frames, frames.size() - 1, s0.w,
                                                  std::nullopt);
  EXPECT_EQ(again.valid, frames.back().estimate.valid);
  EXPECT_EQ(again.frames, frames.back().estimate.frames);
}
