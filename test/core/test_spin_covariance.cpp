// Honest spin covariances (issue 16): the NEES of the brand estimates on seeded synthetic brand
// sequences, including the classes that made the demo's tail (the brand near the spin axis,
// the first frames of a track, a trajectory prior that contradicts the brand, staggered heads
// with jittered triggers), the fallback's widened covariance, and the EKF's weighing of the
// spin input's covariance (an uncertain spin moves the prediction less).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include <Eigen/Cholesky>
#include <Eigen/Geometry>

#include "topspin/estimation/ekf.h"
#include "topspin/estimation/predictor.h"
#include "topspin/eval/accuracy_common.h"
#include "topspin/physics/propagator.h"
#include "topspin/sim/scene.h"
#include "topspin/vision/brand_spin.h"

#include "brand_directions.h"

using namespace topspin;
using namespace topspin::vision;
using topspin::test::jitterRad;
using topspin::test::randomUnit;

namespace {

double nees(const Eigen::Vector3d& e, const Eigen::Matrix3d& C) { return e.dot(C.ldlt().solve(e)); }

enum class Kind { kNormal, kNearAxis, kFirstFrames, kContradictingPrior };

struct Sequence {
  Eigen::Vector3d w;                 ///< true spin [rad/s]
  BrandSpinEstimator est;
  Eigen::Vector3d prior;             ///< the trajectory spin [rad/s]
  Eigen::Matrix3d prior_cov;         ///< its (claimed) covariance
  Eigen::Vector3d prior_truth_err;   ///< prior - w
};

/// One brand track of kind `k`: two heads staggered by half a frame at 120 fps with 0.1-frame
/// trigger jitter, brand readings on a circle of latitude about the axis with per-reading
/// error 0.02 rad / confidence and one systematic rotation (pose error) of 0.01 rad per track;
/// some frames without a reading.
Sequence makeSequence(Kind k, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> U(0, 1);
  Sequence s{Eigen::Vector3d::Zero(), BrandSpinEstimator(), Eigen::Vector3d::Zero(),
             Eigen::Matrix3d::Identity(), Eigen::Vector3d::Zero()};
  s.w = randomUnit(rng) * (60 + 240 * U(rng));
  const Eigen::Vector3d ax = s.w.normalized();
  // The brand's angle from the axis: anywhere in [35, 145] deg, or 10-17 deg (near the axis:
  // circle radius 0.17-0.29, below the old 0.3 limit).
  const double lat = k == Kind::kNearAxis ? (10 + 7 * U(rng)) * M_PI / 180
                                          : (35 + 110 * U(rng)) * M_PI / 180;
  Eigen::Vector3d d0 = Eigen::AngleAxisd(lat, ax.unitOrthogonal()) * ax;
  d0 = Eigen::AngleAxisd(2 * M_PI * U(rng), ax) * d0;
  const Eigen::Matrix3d pose_err = Eigen::AngleAxisd(0.01, randomUnit(rng)).toRotationMatrix();
  const int frames = k == Kind::kFirstFrames ? 3 + static_cast<int>(4 * U(rng)) : 12 + static_cast<int>(30 * U(rng));
  const double T = 1.0 / 120;
  for (int i = 0; i < frames; ++i)
    for (int h = 0; h < 2; ++h) {
      const double t = i * T + h * 0.5 * T - (i % 2 == 1 ? 0.1 * T : 0.0) * h;
      if (U(rng) < 0.3) {
        s.est.addFrame(t, {});
        continue;
      }
      const double conf = 0.5 + 0.5 * U(rng);
      const Eigen::Vector3d d = Eigen::AngleAxisd(s.w.norm() * t, ax) * d0;
      s.est.addFrame(t, {{jitterRad(pose_err * d, 0.02 / conf, rng), conf}});
    }
  // The trajectory prior: honest (error drawn from its covariance), or a confident one that
  // is 200-300 rad/s off (the demo's early-flight trajectory spins: 150-250 rad/s off).
  std::normal_distribution<double> g(0, 1);
  const Eigen::Vector3d sig(250, 60, 60);
  s.prior_cov = sig.cwiseAbs2().asDiagonal();
  if (k == Kind::kContradictingPrior) {
    s.prior_truth_err = randomUnit(rng) * (200 + 100 * U(rng));
    s.prior_cov = Eigen::Matrix3d::Identity() * 20 * 20;
  } else {
    s.prior_truth_err = Eigen::Vector3d(sig.x() * g(rng), sig.y() * g(rng), sig.z() * g(rng));
  }
  s.prior = s.w + s.prior_truth_err;
  return s;
}

/// A serve-like shot toward the robot, seeded: its true states at `rate_hz` over 1.2 s and the
/// index of the first sample after the bounce (size() when it does not bounce).
struct Shot {
  physics::BallState initial;
  std::vector<physics::BallState> truth;
  size_t bounce = 0;
};
Shot flyShot(const physics::Propagator& prop, std::mt19937_64& rng, double spin_y,
             double spin_y_spread, double rate_hz) {
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  physics::BallState s0;
  s0.p = Eigen::Vector3d(1.3 + 0.1 * U(rng), 0.3 * U(rng), 0.30 + 0.05 * U(rng));
  s0.v = Eigen::Vector3d(-5.0 + 0.5 * U(rng), 0.3 * U(rng), 1.3 + 0.2 * U(rng));
  s0.w = Eigen::Vector3d(30 * U(rng), spin_y + spin_y_spread * U(rng), 30 * U(rng));
  std::vector<double> times;
  for (double t = 0; t < 1.2; t += 1.0 / rate_hz) times.push_back(t);
  Shot shot;
  shot.initial = s0;
  shot.truth = prop.statesAt(s0, times, 0.001);
  shot.bounce = shot.truth.size();
  for (size_t i = 1; i < shot.truth.size(); ++i)
    if (shot.truth[i].v.z() > 0 && shot.truth[i - 1].v.z() < 0) {
      shot.bounce = i;
      break;
    }
  return shot;
}

double mean(const std::vector<double>& v) {
  double s = 0;
  for (double x : v) s += x;
  return v.empty() ? NAN : s / v.size();
}

double quantileOf(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  return v.empty() ? NAN : v[std::min(v.size() - 1, static_cast<size_t>(q * v.size()))];
}

}  // namespace

TEST(SpinCovariance, BrandNeesIsHonestOnEveryClass) {
  // Per class, the valid estimates' NEES against the truth: a 3-D Gaussian error with the
  // stated covariance has mean 3; a covariance that hides an error class shows as a mean far
  // above it (before these changes a brand near the axis was refused, a contradicted prior
  // fell back to itself with NEES in the hundreds). Bounds: mean in [1, 6], p95 below 20
  // (χ²₃'s p95 is 7.8; the floors make the covariance conservative for the easy tracks).
  std::mt19937_64 rng(20261222);
  const Kind kinds[] = {Kind::kNormal, Kind::kNearAxis, Kind::kFirstFrames, Kind::kContradictingPrior};
  const char* names[] = {"normal", "near the axis", "first frames", "contradicting prior"};
  std::vector<double> all;
  for (int c = 0; c < 4; ++c) {
    std::vector<double> n;
    int valid = 0, wrong = 0;
    const int tracks = 60;
    for (int i = 0; i < tracks; ++i) {
      Sequence s = makeSequence(kinds[c], rng);
      const BrandSpinEstimate e = s.est.estimate(s.prior, s.prior_cov);
      if (!e.valid) continue;
      ++valid;
      ASSERT_TRUE(e.cov.allFinite());
      const double v = nees(e.w - s.w, e.cov);
      ASSERT_TRUE(std::isfinite(v));
      n.push_back(v);
      all.push_back(v);
      if (v > 50) ++wrong;
    }
    std::printf("%-20s valid %2d of %d: NEES mean %.2f, median %.2f, p95 %.2f, > 50: %d\n", names[c],
                valid, tracks, mean(n), quantileOf(n, 0.5), quantileOf(n, 0.95), wrong);
    ASSERT_GE(valid, kinds[c] == Kind::kFirstFrames ? 5 : tracks / 2) << names[c];
    EXPECT_GE(mean(n), 0.5) << names[c];
    EXPECT_LE(mean(n), 6.0) << names[c];
    EXPECT_LT(quantileOf(n, 0.95), 20.0) << names[c];
    EXPECT_EQ(wrong, 0) << names[c] << ": a confidently wrong brand spin";
  }
  EXPECT_GE(mean(all), 1.0);
  EXPECT_LE(mean(all), 6.0);
}

TEST(SpinCovariance, ContradictedPriorKeepsAnUnambiguousBrand) {
  // Two staggered heads make the brand's rate unambiguous up to 1508 rad/s; a trajectory
  // prior 200-300 rad/s off with a 20 rad/s σ (beyond the gate even once inflated) must not
  // veto it (it did: the spin then fell back to that prior); the brand's rate is the truth's.
  std::mt19937_64 rng(5);
  int kept = 0;
  for (int i = 0; i < 20; ++i) {
    Sequence s = makeSequence(Kind::kContradictingPrior, rng);
    const BrandSpinEstimate e = s.est.estimate(s.prior, s.prior_cov);
    if (!e.valid) continue;
    ++kept;
    EXPECT_TRUE(e.prior_contradicted);
    EXPECT_LT(std::abs(e.rate - s.w.norm()) / s.w.norm(), 0.02);
  }
  EXPECT_GE(kept, 15);
}

TEST(SpinCovariance, FallbackCovarianceCoversAContradictedTrajectorySpin) {
  // The brand refused (here: one head, uniform frames, so aliases 754 rad/s apart fit alike),
  // the spin falls back to the trajectory's. Its covariance as published must cover its error
  // where the brand's candidate contradicts it: the NEES of the (wrong) fallback is then
  // bounded, while the raw trajectory covariance claims a NEES of about 150.
  std::mt19937_64 rng(9);
  std::uniform_real_distribution<double> U(0, 1);
  int widened = 0;
  for (int i = 0; i < 30; ++i) {
    const Eigen::Vector3d w = randomUnit(rng) * (100 + 150 * U(rng));
    const Eigen::Vector3d ax = w.normalized();
    const Eigen::Vector3d d0 = Eigen::AngleAxisd(1.2, ax.unitOrthogonal()) * ax;
    BrandSpinEstimator est;
    for (int k = 0; k < 20; ++k)
      est.addFrame(k / 120.0, {{jitterRad(Eigen::AngleAxisd(w.norm() * k / 120.0, ax) * d0, 0.01, rng), 0.9}});
    const Eigen::Vector3d prior = w + randomUnit(rng) * 250;  // confidently wrong
    const Eigen::Matrix3d prior_cov = Eigen::Matrix3d::Identity() * 20 * 20;
    const BrandSpinEstimate e = est.estimate(prior, prior_cov);
    if (e.valid) continue;  // the prior was not needed
    const Eigen::Matrix3d C = est.fallbackCovariance(e, prior, prior_cov);
    const SpinChoice c = chooseSpin(e, prior, C);
    ASSERT_EQ(c.method, SpinMethod::kTrajectory);
    EXPECT_EQ(c.w, prior);
    const double raw = nees(prior - w, prior_cov), published = nees(c.w - w, c.cov);
    EXPECT_LE(published, raw + 1e-9);
    if (e.w_candidate.squaredNorm() > 0 && published < 16.3 && raw > 16.3) ++widened;
  }
  EXPECT_GE(widened, 5);
}

TEST(SpinCovariance, FallbackSpinIsBayesUnderThePopulationPrior) {
  // The algebra of fallbackSpin at its two ends. A trajectory that learnt nothing (still the
  // filter's prior N(0, 300² I)) is published as the population prior N(0, 100² I). A very
  // confident one (σ 1 rad/s) counts at most as σ trajectory_spin_floor (70 rad/s) along each
  // direction: its mean shrunk by 100² / (100² + 70²), σ 57.3 rad/s.
  const BrandSpinEstimator est;
  BrandSpinEstimate refused;
  const Eigen::Vector3d w(120.0, -40.0, 200.0);
  const auto none =
      est.fallbackSpin(refused, Eigen::Vector3d::Zero(), Eigen::Matrix3d::Identity() * 300.0 * 300.0);
  EXPECT_LT(none.first.norm(), 1e-6);
  EXPECT_LT((none.second - Eigen::Matrix3d::Identity() * 1e4).norm(), 1e-6);
  const auto sure = est.fallbackSpin(refused, w, Eigen::Matrix3d::Identity());
  // The trajectory's likelihood mean m: its posterior mean w without the filter's prior
  // (P' = 1.5² + 30², S₀ = 1.5² 300² + 30² per axis), weighed by 1 / 70² against 1 / 100².
  const double pp = 1.5 * 1.5 + 30.0 * 30.0, s02 = 1.5 * 1.5 * 300.0 * 300.0 + 30.0 * 30.0;
  const Eigen::Vector3d m = w / (1.0 - pp / s02);
  const double k = (1.0 / 4900.0) / (1.0 / 4900.0 + 1e-4);
  EXPECT_LT((sure.first - k * m).norm(), 1e-6 * w.norm());
  EXPECT_NEAR(std::sqrt(sure.second(0, 0)), std::sqrt(1.0 / (1.0 / 4900.0 + 1e-4)), 1e-6);
  EXPECT_NEAR(sure.second(0, 1), 0.0, 1e-9);
  // Without the population prior: the trajectory as the estimator uses it (priorCovariance).
  BrandSpinConfig off;
  off.spin_population_sigma = 0.0;
  const auto kept = BrandSpinEstimator(off).fallbackSpin(refused, w, Eigen::Matrix3d::Identity());
  EXPECT_EQ(kept.first, w);
  EXPECT_NEAR(kept.second(0, 0), 1.5 * 1.5 + 30.0 * 30.0, 1e-9);
}

TEST(SpinCovariance, FallbackSpinIsHonestEarlyInAFlight) {
  // The trajectory fallback is published in the first frames of each flight segment, before
  // the brand track fixes the axis (in the demo: 0.01-0.33 s after the launch or the bounce).
  // There the trajectory filter (spin as state, its weak prior N(0, 300² I)) knows little of
  // the spin, and its covariance as the estimator used it (priorCovariance) put the NEES of
  // spins of at most 300 rad/s at 0.1-0.3. fallbackSpin re-weighs it to the spins' population
  // prior. The scene is the simulator's (spins 0-300 rad/s about any axis, 4-9 m/s), 120 Hz
  // positions with 1.2 mm of white noise per axis (the demo's triangulation RMSE); one sample
  // per flight segment at a random frame of its first 0.3 s. Before the bounce: the NEES mean
  // within the χ²(3) interval, the old covariance's below it. After the bounce (the filter's
  // spin through its rebound model and bounce_spin_sigma, which the population prior does not
  // describe): not overconfident; it is conservative here (mean about 1.5), see
  // docs/results/brand_covariance.md. Seed 21: no constant of the model was set on it.
  const physics::Model model = physics::preset("topspin");
  const physics::Propagator prop(model);
  sim::ShotConfig sc;
  sc.shots = 60;
  sc.seed = 21;
  sc.speed_min = 4.0;
  sc.speed_max = 9.0;
  sc.spin_min = 0.0;
  sc.spin_max = 300.0;
  sc.serve_fraction = 0.0;
  const std::vector<physics::BallState> starts = sim::generateShots(sc, model);
  std::mt19937_64 rng(21);
  const double sigma = 0.0012;
  std::normal_distribution<double> n(0.0, sigma);
  const Eigen::Matrix3d R = Eigen::Matrix3d::Identity() * sigma * sigma;
  const BrandSpinEstimator est;  // the nodelet's defaults
  BrandSpinEstimate refused;     // brand refused without a candidate
  std::vector<double> published[2], before[2], population[2];  // [0] before the bounce, [1] after
  for (const physics::BallState& s0 : starts) {
    std::vector<double> times;
    for (int k = 0; k < 150; ++k) times.push_back(s0.t + k / 120.0);
    const std::vector<physics::BallState> truth = prop.statesAt(s0, times, 0.0005);
    size_t bounce = truth.size();
    for (size_t i = 1; i < truth.size(); ++i)
      if (truth[i].v.z() > 0 && truth[i - 1].v.z() < 0) {
        bounce = i;
        break;
      }
    if (bounce < 40 || bounce + 40 > truth.size()) continue;
    // The frame of each segment at which the sample is taken: 3-36 frames into it.
    std::uniform_int_distribution<size_t> pick(3, 36);
    const size_t at[2] = {pick(rng), bounce + pick(rng) - 2};
    estimation::EkfConfig cfg;  // config/prediction.yaml's trajectory filter
    cfg.spin_as_state = true;
    estimation::BallEkf ekf(model, cfg);
    for (size_t i = 0; i <= at[1]; ++i) {
      ekf.addObservation(truth[i].t, truth[i].p + Eigen::Vector3d(n(rng), n(rng), n(rng)), R);
      if (i != at[0] && i != at[1]) continue;
      const int seg = i == at[0] ? 0 : 1;
      ASSERT_TRUE(ekf.initialized());
      const Eigen::Vector3d w = ekf.state().w;
      const Eigen::Matrix3d P = ekf.covariance().block<3, 3>(estimation::kWx, estimation::kWx);
      const auto f = est.fallbackSpin(refused, w, P);
      ASSERT_TRUE(f.first.allFinite() && f.second.allFinite());
      published[seg].push_back(nees(f.first - truth[i].w, f.second));
      before[seg].push_back(nees(w - truth[i].w, est.fallbackCovariance(refused, w, P)));
      population[seg].push_back(truth[i].w.squaredNorm() /
                                std::pow(est.config().spin_population_sigma, 2));
    }
  }
  ASSERT_GE(published[0].size(), 40u);
  double lo[2], hi[2];
  for (int seg = 0; seg < 2; ++seg) {
    eval::accuracy::chiSquareMeanBounds(3, published[seg].size(), &lo[seg], &hi[seg]);
    std::printf("fallback NEES %s the bounce, %zu segments: mean %.2f (95 %% interval %.2f-%.2f), "
                "median %.2f; the old covariance: mean %.2f; the population prior alone: mean %.2f\n",
                seg == 0 ? "before" : "after", published[seg].size(), mean(published[seg]), lo[seg],
                hi[seg], quantileOf(published[seg], 0.5), mean(before[seg]), mean(population[seg]));
  }
  EXPECT_GT(mean(published[0]), lo[0]) << "the fallback covariance is conservative";
  EXPECT_LT(mean(published[0]), hi[0]) << "the fallback covariance is overconfident";
  EXPECT_LT(mean(before[0]), lo[0]) << "the old covariance was conservative: is the test still seeing it?";
  EXPECT_LT(mean(published[1]), hi[1]) << "the fallback covariance is overconfident after the bounce";
  for (int seg = 0; seg < 2; ++seg)
    EXPECT_LE(static_cast<double>(std::count_if(published[seg].begin(), published[seg].end(),
                                                [](double x) { return x > 7.815; })) /
                  published[seg].size(),
              0.15);
}

TEST(EkfSpinWeighting, AnUncertainSpinMovesThePredictionLess) {
  // A wrong spin input (100 rad/s off) is the prior of the state's spin: with a small
  // covariance the filter keeps it and the bounce point predicted 0.1 s ahead moves with it;
  // with its honest, large covariance the observations correct the spin by their gain and the
  // prediction moves less. With the right spin the prediction is accurate. (As a fixed input,
  // spin_input_prior false, both move it alike.)
  const physics::Model model = physics::preset("topspin");
  physics::Propagator prop(model);
  std::mt19937_64 rng(31);
  std::normal_distribution<double> n(0.0, 0.002);
  const Eigen::Matrix3d R = Eigen::Matrix3d::Identity() * 0.002 * 0.002;
  std::vector<double> moved_sure, moved_unsure;
  for (int shot = 0; shot < 12; ++shot) {
    const Shot fl = flyShot(prop, rng, -120.0, 30.0, 150.0);
    const std::vector<physics::BallState>& truth = fl.truth;
    const size_t bounce = fl.bounce;
    if (bounce == truth.size() || bounce < 40) continue;  // into the net: no bounce to predict
    const size_t decide = bounce - 15;  // 0.1 s before the bounce
    std::vector<Eigen::Vector3d> z;
    for (const auto& s : truth) z.push_back(s.p + Eigen::Vector3d(n(rng), n(rng), n(rng)));
    const Eigen::Vector3d wrong = fl.initial.w + randomUnit(rng) * 100.0;
    auto bounceAt = [&](const Eigen::Vector3d& w, double sigma) {
      estimation::EkfConfig cfg;
      cfg.spin_input_prior = true;  // TrajectoryPrediction's default with a spin input
      estimation::BallEkf ekf(model, cfg);
      ekf.setSpin(w, Eigen::Matrix3d::Identity() * sigma * sigma);
      for (size_t i = 0; i <= decide; ++i) ekf.addObservation(truth[i].t, z[i], R);
      const estimation::Prediction p = estimation::predict(model, ekf.state(), ekf.covariance(), {});
      EXPECT_TRUE(p.ok && p.has_bounce);
      return Eigen::Vector2d(p.bounce.p.head<2>());
    };
    const Eigen::Vector2d right = bounceAt(fl.initial.w, 1.0);
    // The contact lies between the samples before and after it.
    const Eigen::Vector2d a = truth[bounce - 1].p.head<2>(), b = truth[bounce].p.head<2>();
    const double u = std::clamp((right - a).dot(b - a) / (b - a).squaredNorm(), 0.0, 1.0);
    EXPECT_LT((right - (a + u * (b - a))).norm(), 0.02) << "shot " << shot;  // sanity
    moved_sure.push_back((bounceAt(wrong, 1.0) - right).norm());
    moved_unsure.push_back((bounceAt(wrong, 100.0) - right).norm());
  }
  std::printf("bounce point moved by a spin 100 rad/s off: median %.1f mm (sigma 1 rad/s), "
              "%.1f mm (sigma 100 rad/s)\n",
              1e3 * quantileOf(moved_sure, 0.5), 1e3 * quantileOf(moved_unsure, 0.5));
  EXPECT_LT(quantileOf(moved_unsure, 0.5), 0.85 * quantileOf(moved_sure, 0.5));
  int less = 0;
  for (size_t i = 0; i < moved_sure.size(); ++i) less += moved_unsure[i] < moved_sure[i];
  ASSERT_GE(moved_sure.size(), 8u);
  std::printf("moved less in %d of %zu shots\n", less, moved_sure.size());
  EXPECT_GE(less, static_cast<int>(moved_sure.size()) * 2 / 3);
}

TEST(EkfSpinWeighting, ASpinAfterTheBounceEntersAtTheBounce) {
  // spin_input_prior: a spin stamped after the bounce (the brand restarts there) enters as a
  // measurement of ω at the bounce and re-filters only the flight after it. Re-filtering the
  // whole flight with it (setSpin without a stamp) made it the prior of the spin before the
  // bounce, and the rebound turned that into a wrong spin after it (the return's input).
  const physics::Model model = physics::preset("topspin");
  physics::Propagator prop(model);
  std::mt19937_64 rng(47);
  std::normal_distribution<double> n(0.0, 0.002);
  const Eigen::Matrix3d R = Eigen::Matrix3d::Identity() * 0.002 * 0.002;
  const Eigen::Matrix3d C = Eigen::Matrix3d::Identity() * 2.0 * 2.0;  // the brand's σ 2 rad/s
  std::vector<double> err_stamped, err_whole, spin_stamped, spin_whole;
  for (int shot = 0; shot < 12; ++shot) {
    const Shot fl = flyShot(prop, rng, -150.0, 50.0, 120.0);
    const std::vector<physics::BallState>& truth = fl.truth;
    const size_t bounce = fl.bounce;
    const size_t now = bounce + 12, ahead = now + 18;  // 0.1 s after the bounce, 0.15 s on
    if (bounce < 30 || ahead >= truth.size() || truth[ahead].p.z() < 0.05) continue;
    const Eigen::Vector3d w_after = truth[bounce + 1].w;
    std::vector<Eigen::Vector3d> z;  // the same observations for both
    for (const auto& st : truth) z.push_back(st.p + Eigen::Vector3d(n(rng), n(rng), n(rng)));
    auto run = [&](bool stamped, Eigen::Vector3d* w_state) {
      estimation::EkfConfig cfg;
      cfg.spin_input_prior = true;
      estimation::BallEkf ekf(model, cfg);
      ekf.setSpin(fl.initial.w, C, truth[0].t);
      for (size_t i = 0; i <= now; ++i) {
        ekf.addObservation(truth[i].t, z[i], R);
        // The brand's spin, every frame: before the bounce the spin before it, after it (from
        // 4 frames on, the brand's min_frames) the spin after it.
        if (i + 1 < bounce) ekf.setSpin(truth[i].w, C, truth[i].t);
        if (i >= bounce + 4) {
          if (stamped) ekf.setSpin(w_after, C, truth[i].t);
          else ekf.setSpin(w_after, C);
        }
      }
      EXPECT_EQ(ekf.bounces(), 1) << "shot " << shot;
      *w_state = ekf.state().w;
      const physics::BallState at = prop.statesAt(ekf.state(), {truth[ahead].t}, 0.001)[0];
      return (at.p - truth[ahead].p).norm();
    };
    Eigen::Vector3d ws, ww;
    err_stamped.push_back(run(true, &ws));
    err_whole.push_back(run(false, &ww));
    spin_stamped.push_back((ws - w_after).norm());
    spin_whole.push_back((ww - w_after).norm());
  }
  ASSERT_GE(err_stamped.size(), 8u);
  std::printf("after the bounce, 0.15 s ahead: position error median %.1f mm (spin at the bounce), "
              "%.1f mm (whole flight re-filtered); spin error median %.1f / %.1f rad/s\n",
              1e3 * quantileOf(err_stamped, 0.5), 1e3 * quantileOf(err_whole, 0.5),
              quantileOf(spin_stamped, 0.5), quantileOf(spin_whole, 0.5));
  // The state's spin after the bounce is the brand's (σ 2 rad/s), not the rebound of it.
  EXPECT_LT(quantileOf(spin_stamped, 0.5), 5.0);
  EXPECT_LT(quantileOf(spin_stamped, 0.5), 0.5 * quantileOf(spin_whole, 0.5));
  // Over 0.15 s the position is set by the velocity after the bounce (12 observations), not by
  // a 10 rad/s spin error: not worse.
  EXPECT_LT(quantileOf(err_stamped, 0.5), 1.1 * quantileOf(err_whole, 0.5));
}

TEST(EkfSpinWeighting, AnEarlierFlightsSpinIsNotTheNextFlightsConfidentPrior) {
  // spin_input_prior: the last spin of a flight stays the filter's spin input when the next
  // shot starts (the filter restarts on the gap between them). Taken with its covariance, the
  // new shot's first predictions were confidently wrong (the two-machine runs, issue 19: 0.44 to
  // 0.49 m off at 8-9 sigma, every run, the same shot). Now: the prior of a flight that starts
  // more than max_gap after the spin's stamp (or with no spin given) has init_spin_sigma, so
  // the true bounce is inside the predicted covariance; the flight's own spin, once it comes,
  // is a confident prior again. Shot pairs of opposite spin, seeded.
  const physics::Model model = physics::preset("topspin");
  physics::Propagator prop(model);
  std::mt19937_64 rng(59);
  std::normal_distribution<double> n(0.0, 0.002);
  const Eigen::Matrix3d R = Eigen::Matrix3d::Identity() * 0.002 * 0.002;
  const Eigen::Matrix3d C = Eigen::Matrix3d::Identity() * 2.0 * 2.0;  // the brand's σ 2 rad/s
  estimation::EkfConfig cfg;
  cfg.spin_input_prior = true;  // TrajectoryPrediction's default with a spin input
  std::vector<double> d2_early;
  int pairs = 0;
  for (int k = 0; k < 16 && pairs < 8; ++k) {
    // 1 kHz truth, observations every 7th sample (143 Hz); A with topspin, B with backspin.
    const Shot a = flyShot(prop, rng, -220.0, 30.0, 1000.0);
    const Shot b = flyShot(prop, rng, 220.0, 30.0, 1000.0);
    if (b.bounce == b.truth.size() || b.bounce < 300) continue;  // B into the net
    ++pairs;
    const double gap = 0.4;                        // the simulator's gap between shots [s]
    const double tb = a.truth.back().t + gap;      // B's clock offset
    estimation::BallEkf ekf(model, cfg);
    for (size_t i = 0; i < a.truth.size(); i += 7) {
      ekf.addObservation(a.truth[i].t, a.truth[i].p + Eigen::Vector3d(n(rng), n(rng), n(rng)), R);
      if (i == 350) ekf.setSpin(a.initial.w, C, a.truth[i].t);  // A's brand spin, mid-flight
    }
    // B's first 10 observations, A's spin still the input: the early prediction of B's bounce.
    size_t i = 0;
    for (int m = 0; m < 10; ++m, i += 7)
      ekf.addObservation(tb + b.truth[i].t,
                         b.truth[i].p + Eigen::Vector3d(n(rng), n(rng), n(rng)), R);
    const double early_w_var = ekf.covariance().block<3, 3>(6, 6).diagonal().minCoeff();
    EXPECT_GT(early_w_var, 0.25 * cfg.init_spin_sigma * cfg.init_spin_sigma)
        << "pair " << k << ": A's spin taken as B's confident prior";
    const estimation::Prediction p = estimation::predict(model, ekf.state(), ekf.covariance(), {});
    ASSERT_TRUE(p.ok && p.has_bounce) << "pair " << k;
    const Eigen::Vector2d e = p.bounce.p.head<2>() - b.truth[b.bounce].p.head<2>();
    const Eigen::Matrix2d S = p.bounce_cov.topLeftCorner<2, 2>();
    d2_early.push_back(e.dot(S.ldlt().solve(e)));
    // B's own spin arrives (stamped on B): a confident prior again, the prediction accurate.
    ekf.setSpin(b.initial.w, C, tb + b.truth[i].t);
    const double own_w_var = ekf.covariance().block<3, 3>(6, 6).diagonal().maxCoeff();
    EXPECT_LT(own_w_var, 2.0 * 2.0 * 1.01)
        << "pair " << k;
    for (int m = 0; m < 30; ++m, i += 7)
      ekf.addObservation(tb + b.truth[i].t,
                         b.truth[i].p + Eigen::Vector3d(n(rng), n(rng), n(rng)), R);
    const estimation::Prediction q = estimation::predict(model, ekf.state(), ekf.covariance(), {});
    ASSERT_TRUE(q.ok && q.has_bounce) << "pair " << k;
    EXPECT_LT((q.bounce.p.head<2>() - b.truth[b.bounce].p.head<2>()).norm(), 0.05) << "pair " << k;
  }
  ASSERT_GE(pairs, 5);
  // Consistent: within 5 sigma (d2 25, the two-machine checker's "confidently wrong" bound).
  for (double d2 : d2_early) EXPECT_LT(d2, 25.0);
  // No spin given at all: ω unknown, not a confident zero.
  estimation::BallEkf fresh(model, cfg);
  fresh.addObservation(1.0, Eigen::Vector3d(1.3, 0.0, 0.3), R);
  EXPECT_NEAR(fresh.covariance()(6, 6), cfg.init_spin_sigma * cfg.init_spin_sigma, 1e-6);
}
