// The demo's scoring: decision-time attribution, errors, quantiles and the contract JSON keys.
#include <gtest/gtest.h>
#include <algorithm>
#include <cmath>
#include <random>

#include "topspin/eval/accuracy_common.h"
#include "topspin/eval/prediction_score.h"

using namespace topspin;

TEST(PredictionScore, QuantileInterpolates) {
  EXPECT_DOUBLE_EQ(eval::quantile({3, 1, 2}, 0.5), 2.0);
  EXPECT_DOUBLE_EQ(eval::quantile({1, 2, 3, 4}, 0.5), 2.5);
  EXPECT_DOUBLE_EQ(eval::quantile({0, 10}, 0.9), 9.0);
  EXPECT_TRUE(std::isnan(eval::quantile({}, 0.5)));
}

TEST(PredictionScore, UsesTheLastPredictionBeforeTheLead) {
  eval::PredictionScorer scorer;
  eval::TruthRecord t;
  t.id = "a";
  t.t_launch = 10.0;
  t.t_end = 10.6;
  t.has_bounce = true;
  t.t_bounce = 10.3;
  t.bounce_p = Eigen::Vector3d(-0.5, 0.1, 0.02);
  t.has_hit = true;
  t.t_hit = 10.5;
  t.hit_p = Eigen::Vector3d(-1.37, 0.1, 0.2);
  t.spin = Eigen::Vector3d(0, -100, 0);
  scorer.addTruth(t);
  auto pred = [&](double ts, double err) {
    eval::ScoredPrediction p;
    p.t_start = ts;
    p.t_received = ts + 0.002;
    p.has_bounce = true;
    p.bounce_p = t.bounce_p + Eigen::Vector3d(err, 0, 0.5);  // z error does not count
    p.has_hit = true;
    p.hit_p = t.hit_p + Eigen::Vector3d(0, 0, err);
    p.spin_valid = true;
    p.spin = Eigen::Vector3d(0, -90, 0);
    return p;
  };
  EXPECT_TRUE(scorer.addPrediction(pred(10.05, 0.05)));
  EXPECT_TRUE(scorer.addPrediction(pred(10.19, 0.01)));  // last before 10.2: bounce decision
  EXPECT_TRUE(scorer.addPrediction(pred(10.25, 0.03)));  // too late for the bounce
  EXPECT_TRUE(scorer.addPrediction(pred(10.39, 0.02)));  // last before 10.4: hit decision
  EXPECT_TRUE(scorer.addPrediction(pred(10.45, 0.09)));
  EXPECT_FALSE(scorer.addPrediction(pred(11.0, 0.0))) << "outside every shot";
  const eval::ScoreSummary s = scorer.summary();
  EXPECT_EQ(s.shots, 1);
  EXPECT_EQ(s.shots_tracked, 1);
  EXPECT_EQ(s.predictions, 5);
  ASSERT_EQ(s.bounce_errors.size(), 1u);
  EXPECT_NEAR(s.bounce_errors[0], 0.01, 1e-12);
  ASSERT_EQ(s.hit_errors.size(), 1u);
  EXPECT_NEAR(s.hit_errors[0], 0.02, 1e-12);
  EXPECT_NEAR(eval::quantile(s.latencies, 0.5), 0.002, 1e-9);
  ASSERT_EQ(s.spin_rate_pct.size(), 1u);
  EXPECT_NEAR(s.spin_rate_pct[0], 10.0, 1e-9);
  EXPECT_NEAR(s.spin_axis_deg[0], 0.0, 1e-6);
  const std::string json = s.toJson();
  for (const char* key : {"\"shots\"", "\"triangulation_rmse_m\": null", "\"bounce_error_median_m\"",
                          "\"hit_error_median_m\"", "\"latency_p50_s\"", "\"latency_p99_s\"",
                          "\"spin_rate_error_median_pct\"", "\"spin_axis_error_median_deg\""})
    EXPECT_NE(json.find(key), std::string::npos) << key;
  EXPECT_NE(s.table().find("bounce point error"), std::string::npos);
  EXPECT_NE(json.find("\"rebound_restitution_learnt\": null"), std::string::npos);
  // No wake-up probe (positions mode): null, and no table row.
  EXPECT_NE(json.find("\"wake_latency_p99_s\": null"), std::string::npos);
  EXPECT_EQ(s.table().find("wake-up"), std::string::npos);
  for (double w : {0.0001, 0.0002, 0.0003, -1.0, std::nan("")}) scorer.addWakeLatency(w);
  const eval::ScoreSummary wk = scorer.summary();
  ASSERT_EQ(wk.wake_latencies.size(), 3u) << "a negative (timed-out) or non-finite ping is not a wake-up";
  EXPECT_NE(wk.toJson().find("\"wake_latency_p50_s\": 0.0002"), std::string::npos) << wk.toJson();
  EXPECT_NE(wk.table().find("bare thread wake-up (probe)"), std::string::npos);
  scorer.setRebound("sliding_rolling", 0.9, 0.2, 12);
  const eval::ScoreSummary r = scorer.summary();
  EXPECT_NE(r.toJson().find("\"rebound_restitution_learnt\": 0.9,"), std::string::npos);
  EXPECT_NE(r.table().find("e 0.900, mu 0.200 from 12 bounces"), std::string::npos);
}

TEST(PredictionScore, UnpredictedShotsAreCountedAndNull) {
  eval::PredictionScorer scorer;
  eval::TruthRecord t;
  t.t_launch = 0;
  t.t_end = 1;
  t.has_bounce = t.has_hit = true;
  t.t_bounce = 0.5;
  t.t_hit = 0.8;
  scorer.addTruth(t);
  const eval::ScoreSummary s = scorer.summary();
  EXPECT_EQ(s.shots, 1);
  EXPECT_EQ(s.shots_tracked, 0);
  EXPECT_NE(s.toJson().find("\"bounce_error_median_m\": null"), std::string::npos);
}

TEST(PredictionScore, TriangulationRmsePairsObservationsWithTruthByStamp) {
  // Errors of random size (seeded) at random stamps, truth and observation in either order;
  // unmatched stamps must not count.
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> U(0.0005, 0.004);
  eval::PredictionScorer scorer;
  double sq = 0.0;
  const int n = 40;
  for (int k = 0; k < n; ++k) {
    const std::int64_t ns = 1000000000LL + k * 6666667LL;
    const Eigen::Vector3d truth(-0.5 + 0.01 * k, 0.1, 0.3);
    const Eigen::Vector3d dir = Eigen::Vector3d::Random().normalized();
    const double e = U(rng);
    sq += e * e;
    if (k % 2) {
      scorer.addTruePosition(ns, truth);
      scorer.addObservation(ns, truth + e * dir);
    } else {
      scorer.addObservation(ns, truth + e * dir);
      scorer.addTruePosition(ns, truth);
    }
    scorer.addTruePosition(ns + 1, truth + Eigen::Vector3d(1, 1, 1));  // no observation
  }
  scorer.addObservation(5, Eigen::Vector3d(9, 9, 9));  // no truth
  const eval::ScoreSummary s = scorer.summary();
  ASSERT_EQ(s.triangulation_errors.size(), static_cast<std::size_t>(n));
  EXPECT_NEAR(s.triangulationRmse(), std::sqrt(sq / n), 1e-12);
  EXPECT_NE(s.toJson().find("\"triangulation_rmse_m\": 0.00"), std::string::npos) << s.toJson();
  EXPECT_NE(s.table().find("triangulation error"), std::string::npos);
}

TEST(PredictionScore, PipelineLatenciesReplaceStampLatencies) {
  eval::PredictionScorer scorer;
  eval::TruthRecord t;
  t.t_launch = 1.0;
  t.t_end = 2.0;
  scorer.addTruth(t);
  eval::ScoredPrediction p;
  p.t_start = 1.5;
  p.t_received = 1.5;  // simulated time: no latency visible
  scorer.addPrediction(p);
  EXPECT_FALSE(scorer.summary().latency_from_images);
  scorer.addPipelineLatency(0.003);
  scorer.addPipelineLatency(0.001);
  const eval::ScoreSummary s = scorer.summary();
  EXPECT_TRUE(s.latency_from_images);
  EXPECT_DOUBLE_EQ(eval::quantile(s.latencies, 0.5), 0.002);
  EXPECT_NE(s.table().find("images -> prediction"), std::string::npos);
}

TEST(PredictionScore, BrandModeTrackingErrorsAndSpinSource) {
  eval::PredictionScorer none;
  EXPECT_NE(none.summary().toJson().find("\"tracking_error_median_px\": null"), std::string::npos);
  EXPECT_NE(none.summary().toJson().find("\"spin_brand_share\": null"), std::string::npos);
  EXPECT_NE(none.summary().toJson().find("\"tracking_lock_share\": null"), std::string::npos);
  EXPECT_EQ(none.summary().table().find("pan-tilt lock"), std::string::npos);
  eval::PredictionScorer s;
  for (bool locked : {false, true, true, true, false}) s.addTrackingFrame(locked);
  for (double px : {1.0, 2.0, 3.0, 9.0, std::nan("")}) s.addTrackingError(px);
  s.addSpinMessage(true);
  s.addSpinMessage(true);
  s.addSpinMessage(false);
  s.addSpinMessage(true);
  const eval::ScoreSummary r = s.summary();
  EXPECT_EQ(r.tracking_errors_px.size(), 4u);  // the NaN is not a measurement
  const std::string json = r.toJson();
  EXPECT_NE(json.find("\"tracking_error_median_px\": 2.5,"), std::string::npos) << json;
  EXPECT_NE(json.find("\"tracking_error_max_px\": 9,"), std::string::npos) << json;
  EXPECT_NE(json.find("\"spin_brand_share\": 0.75,"), std::string::npos) << json;
  EXPECT_NE(r.table().find("3 of 4"), std::string::npos) << r.table();
  EXPECT_NE(json.find("\"tracking_lock_share\": 0.6,"), std::string::npos) << json;
  EXPECT_NE(r.table().find("(max 9.0; 4 locked frames)"), std::string::npos) << r.table();
  EXPECT_NE(r.table().find("3 of the 5 cycles that saw the ball (60 %)"), std::string::npos)
      << r.table();
}

TEST(PredictionScore, SpinNeesAgainstTheTruthAtEachStamp) {
  // Estimates stamped between the simulator's frames, arriving before or after the frames
  // around them, are scored against the interpolated truth; none across a bounce (the truth's
  // spin jumps), none with a covariance that is not positive definite. Seeded Gaussian errors
  // drawn from the stated covariance give a mean NEES near 3.
  eval::PredictionScorer s;
  EXPECT_NE(s.summary().toJson().find("\"spin_nees_mean\": null"), std::string::npos);
  std::mt19937_64 rng(4);
  std::normal_distribution<double> g(0.0, 1.0);
  const Eigen::Matrix3d C = Eigen::Vector3d(4.0, 1.0, 9.0).asDiagonal();
  auto truth = [](double t) { return Eigen::Vector3d(10.0 + 100.0 * t, -150.0, 20.0); };
  const double T = 1.0 / 120;
  for (int k = 0; k < 400; ++k) {
    const double t = k * T, te = t - 0.5 * T;  // an estimate half a frame before this frame
    const Eigen::Vector3d e(2.0 * g(rng), 1.0 * g(rng), 3.0 * g(rng));
    if (k % 2 == 0) s.addTrueSpin(t, truth(t));  // the frame first, then the late estimate
    if (k > 0) s.addSpinEstimate(te, truth(te) + e, C);
    if (k % 2 == 1) s.addTrueSpin(t, truth(t));  // the estimate first
  }
  const eval::ScoreSummary r = s.summary();
  ASSERT_EQ(r.spin_nees.size(), 399u);
  double mean = 0;
  for (double v : r.spin_nees) mean += v / r.spin_nees.size();
  EXPECT_NEAR(mean, 3.0, 0.5);
  // A bounce between two frames: the estimate between them is not scored; a singular
  // covariance is not scored either.
  s.addTrueSpin(400 * T, Eigen::Vector3d(0.0, 80.0, 0.0));
  s.addSpinEstimate(399.5 * T, truth(399.5 * T), C);
  s.addSpinEstimate(400 * T, Eigen::Vector3d(0.0, 80.0, 0.0), Eigen::Matrix3d::Zero());
  EXPECT_EQ(s.summary().spin_nees.size(), 399u);
  const std::string json = s.summary().toJson();
  EXPECT_NE(json.find("\"spin_nees_samples\": 399"), std::string::npos) << json;
  EXPECT_NE(json.find("\"spin_rate_error_p90_pct\": null"), std::string::npos) << json;
  EXPECT_NE(s.summary().table().find("spin NEES over 399"), std::string::npos);
}

TEST(PredictionScore, SpinNeesPerTrackTakesEachTracksLastMessage) {
  // Two shots, each with a bounce: brand messages (method 0) and trajectory fallbacks
  // (method 1) interleaved in every flight segment, the brand's second-shot segment split by a
  // 0.2 s gap. Each track counts once, with its last message's NEES: 2 + 3 brand tracks and 4
  // fallback tracks; the JSON carries the per-track mean with its χ²(3) interval for 9 samples.
  eval::PredictionScorer s;
  const double T = 1.0 / 120;
  for (int shot = 0; shot < 2; ++shot) {
    eval::TruthRecord r;
    r.id = std::to_string(shot);
    r.t_launch = 10.0 * shot;
    r.t_end = r.t_launch + 1.0;
    r.has_bounce = true;
    r.t_bounce = r.t_launch + 0.5;
    s.addTruth(r);
  }
  // The truth: constant spin before each bounce, another after (the jump is not scored).
  auto truth = [](double t) {
    const double u = std::fmod(t, 10.0);
    return u < 0.5 ? Eigen::Vector3d(0, -200, 0) : Eigen::Vector3d(0, -120, 30);
  };
  for (int k = 0; k <= static_cast<int>(11.0 / T); ++k) s.addTrueSpin(k * T, truth(k * T));
  std::mt19937_64 rng(12);
  std::normal_distribution<double> g(0.0, 1.0);
  const Eigen::Matrix3d C = Eigen::Matrix3d::Identity();
  std::vector<double> last_brand, last_traj;  // the last NEES of each track, in order
  for (int shot = 0; shot < 2; ++shot)
    for (int seg = 0; seg < 2; ++seg) {
      const double t0 = 10.0 * shot + 0.5 * seg + 0.05;
      double nb = -1, nt = -1;
      for (int k = 0; k < 40; ++k) {
        const double t = t0 + (k + 0.5) * T;
        const Eigen::Vector3d e(g(rng), g(rng), g(rng));
        if (k % 3 == 0) {
          s.addSpinEstimate(t, truth(t) + 2.0 * e, C, 1, shot);
          nt = 4.0 * e.squaredNorm();
          continue;
        }
        const bool gap = shot == 1 && seg == 0 && k >= 10 && k < 34;  // no brand for 0.2 s
        if (gap) continue;
        if (shot == 1 && seg == 0 && k == 34) last_brand.push_back(nb);  // the track before it
        s.addSpinEstimate(t, truth(t) + e, C, 0, shot);
        nb = e.squaredNorm();
      }
      last_brand.push_back(nb);
      last_traj.push_back(nt);
    }
  const eval::ScoreSummary r = s.summary();
  ASSERT_EQ(r.spin_track_nees_brand.size(), 5u);
  ASSERT_EQ(r.spin_track_nees_trajectory.size(), 4u);
  ASSERT_EQ(r.spin_track_nees.size(), 9u);
  for (size_t i = 0; i < last_traj.size(); ++i)
    EXPECT_NEAR(r.spin_track_nees_trajectory[i], last_traj[i], 1e-9) << i;
  ASSERT_EQ(last_brand.size(), 5u);
  for (size_t i = 0; i < last_brand.size(); ++i)
    EXPECT_NEAR(r.spin_track_nees_brand[i], last_brand[i], 1e-9) << i;
  double lo = 0, hi = 0;
  eval::accuracy::chiSquareMeanBounds(3, 9, &lo, &hi);
  EXPECT_NEAR(r.spinTrackNeesLo95(), lo, 1e-12);
  EXPECT_NEAR(r.spinTrackNeesHi95(), hi, 1e-12);
  EXPECT_LT(lo, 3.0);
  EXPECT_GT(hi, 3.0);
  const std::string json = r.toJson();
  for (const char* key : {"\"spin_track_nees_mean\": ", "\"spin_track_nees_lo95\": ",
                          "\"spin_track_nees_hi95\": ", "\"spin_track_nees_median\": ",
                          "\"spin_track_nees_above95_fraction\": ", "\"spin_tracks\": 9",
                          "\"spin_tracks_brand\": 5", "\"spin_nees_median\": ",
                          "\"spin_nees_above95_fraction\": "})
    EXPECT_NE(json.find(key), std::string::npos) << key << "\n" << json;
  EXPECT_EQ(json.find("\"spin_track_nees_mean\": null"), std::string::npos) << json;
  EXPECT_NE(r.table().find("spin NEES per track (9: 5 brand, 4 trajectory"), std::string::npos) << r.table();
}
