// Pan-tilt tracking in a simulated loop at 120 Hz: ViSP servo on the ball's image point with
// feed-forward from the predicted trajectory keeps the ball within 10 px of the image centre up
// to 10 m/s despite command latency; without the prediction it does not. Head dynamics
// (latency, velocity and acceleration limits, joint limits), ball lost, bad commands.
#include <gtest/gtest.h>

#include <cmath>
#include <algorithm>
#include <random>
#include <vector>

#include "topspin/physics/propagator.h"
#include "topspin/sim/brand_scene.h"
#include "topspin/sim/scene.h"
#include "topspin/pantilt/pan_tilt_layout.h"
#include "topspin/pantilt/pan_tilt_servo.h"

using namespace topspin;
using namespace topspin::vision;
using namespace topspin::pantilt;

namespace {

constexpr int kPreRoll = 15;
constexpr int kSettle = 8;  // frames to pull in the prediction's error once the ball is seen

struct LoopResult {
  double max_error_px = 0.0;  // after acquisition
  bool limit_reported = false, non_finite = false;
  int lost_frames = 0, frames_over_10px = 0;
  double final_error_px = 0.0;
};

/// Flies s0 for `frames` frames; the head at `kin`, starting 0.1 rad off, tracks it. The
/// predictor starts from a noisy state (5 mm, 0.05 m/s). The first `kPreRoll` frames see no
/// ball (not yet in view: the head points at the prediction), nor do frames in [drop_from,
/// drop_to). The error counts from kSettle frames after the ball is seen (again) until
/// shortly before the first event (bounce, net, hitting plane).
LoopResult trackLoop(const physics::BallState& s0, const PanTiltKinematics& kin,
                     const PanTiltLimits& lim, bool feed_forward, int frames,
                     std::mt19937_64& rng, int drop_from = -1, int drop_to = -1,
                     bool through_bounce = false) {
  const physics::Propagator prop(physics::preset("topspin"));
  std::normal_distribution<double> g(0, 1);
  physics::BallState sp = s0;  // the predictor's (estimated) state
  sp.p += 0.005 * Eigen::Vector3d(g(rng), g(rng), g(rng));
  sp.v += 0.05 * Eigen::Vector3d(g(rng), g(rng), g(rng));
  const LongLensIntrinsics K;
  PanTiltServo servo(K, PanTiltServoConfig{});
  // The head starts pointing 0.1 rad away from the ball.
  PanTiltHead head(kin, lim, kin.aim(s0.p) + Eigen::Vector2d(0.1, -0.05));
  BallPredictor predict;
  if (feed_forward)
    predict = [&](double t) -> std::optional<Eigen::Vector3d> {
      return prop.statesAt(sp, {std::max(t, sp.t)})[0].p;
    };
  LoopResult res;
  const double T = 1 / 120.0;
  // The error counts until two frames before the first event (bounce, net, hitting plane):
  // the feed-forward looks latency + T/2 ahead, and a predicted bounce a few ms off the true
  // one turns the ball the wrong way for a frame or two (reported, not hidden: see
  // BounceTransientIsBrief); the simulated ball also stops dead at the net.
  physics::FlyOptions fo;
  fo.record = false;
  const physics::FlightResult flight = prop.fly(s0, fo);
  const double t_bounce = flight.events.empty() ? 1e9 : flight.events.front().before.t;
  for (int k = 0; k < frames; ++k) {
    const double t = s0.t + k * T;
    head.advanceTo(t);
    const Eigen::Vector3d p = prop.statesAt(s0, {t})[0].p;
    const Eigen::Vector3d pc = head.cameraPose().inverse() * p;
    std::optional<Eigen::Vector2d> px;
    if (pc.z() > 0) {
      const Eigen::Vector2d uv = K.project(pc) + 0.3 * Eigen::Vector2d(g(rng), g(rng));
      if (uv.x() >= 0 && uv.x() < K.width && uv.y() >= 0 && uv.y() < K.height &&
          k >= kPreRoll && !(k >= drop_from && k < drop_to))
        px = uv;
    }
    if (!px) ++res.lost_frames;
    const ServoOutput out = servo.update(t, px, head, predict);
    if (!out.qdot.allFinite()) res.non_finite = true;
    if (out.at_joint_limit) res.limit_reported = true;
    head.command(t, out.qdot);
    const double err = pc.z() > 0 ? (K.project(pc) - K.centre()).norm() : 1e9;
    if (k >= kPreRoll + kSettle) {
      res.final_error_px = err;
      if (err > 10.0) ++res.frames_over_10px;
    }
    if (k >= kPreRoll + kSettle && (through_bounce || t < t_bounce - 2 * T) && !(k >= drop_from && k < drop_to + kSettle)) res.max_error_px = std::max(res.max_error_px, err);
  }
  return res;
}

physics::BallState shot(double speed, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> U(-1, 1);
  physics::BallState s;
  s.p = Eigen::Vector3d(1.3, 0.4 * U(rng), 0.3);
  const Eigen::Vector3d target(-1.2, 0.5 * U(rng), 0.3);
  s.v = (target - s.p).normalized() * speed + Eigen::Vector3d(0, 0, 1.0);
  s.w = Eigen::Vector3d(U(rng), U(rng), U(rng)) * 100;
  return s;
}

}  // namespace

TEST(PanTiltServo, KeepsTheBallWithin10PxUpTo10MetresPerSecond) {
  std::mt19937_64 rng(6);
  const auto heads = sim::BrandSceneConfig::defaultHeads();
  for (double speed : {4.0, 7.0, 10.0}) {
    for (int i = 0; i < 3; ++i) {
      const physics::BallState s0 = shot(speed, rng);
      for (size_t h = 0; h < heads.size(); ++h) {
        const LoopResult r = trackLoop(s0, heads[h], PanTiltLimits{}, true, 45, rng);
        EXPECT_FALSE(r.non_finite);
        EXPECT_LE(r.max_error_px, 10.0) << "speed " << speed << " head " << h << " shot " << i;
      }
    }
  }
}

TEST(PanTiltServo, BounceTransientIsBrief) {
  // Through the bounce: the error may peak for a few frames, then settles again.
  std::mt19937_64 rng(10);
  const auto heads = sim::BrandSceneConfig::defaultHeads();
  const physics::BallState s0 = shot(7.0, rng);
  const LoopResult r = trackLoop(s0, heads[0], PanTiltLimits{}, true, 60, rng, -1, -1, true);
  std::printf("through the bounce: peak %.1f px, frames over 10 px %d, final %.1f px\n",
              r.max_error_px, r.frames_over_10px, r.final_error_px);
  EXPECT_LE(r.frames_over_10px, 4);
  EXPECT_LE(r.final_error_px, 10.0);
}

TEST(PanTiltServo, FeedForwardIsWhatCancelsTheLatency) {
  std::mt19937_64 rng(7);
  const auto heads = sim::BrandSceneConfig::defaultHeads();
  const physics::BallState s0 = shot(10.0, rng);
  std::mt19937_64 rng2 = rng;
  const LoopResult with = trackLoop(s0, heads[0], PanTiltLimits{}, true, 40, rng);
  const LoopResult without = trackLoop(s0, heads[0], PanTiltLimits{}, false, 40, rng2);
  std::printf("max error: with feed-forward %.1f px, servo alone %.1f px\n", with.max_error_px,
              without.max_error_px);
  EXPECT_LE(with.max_error_px, 10.0);
  EXPECT_GT(without.max_error_px, 2 * with.max_error_px);
}

TEST(PanTiltServo, BallLostThenRecovered) {
  std::mt19937_64 rng(8);
  const auto heads = sim::BrandSceneConfig::defaultHeads();
  const physics::BallState s0 = shot(8.0, rng);
  // No image for frames 15-29: the head follows the prediction and finds the ball again.
  const LoopResult r = trackLoop(s0, heads[1], PanTiltLimits{}, true, 45, rng, 15, 30);
  EXPECT_GE(r.lost_frames, kPreRoll + 15);
  EXPECT_LE(r.max_error_px, 10.0);
  EXPECT_FALSE(r.non_finite);
  // Lost with no prediction: hold, say so.
  PanTiltServo servo(LongLensIntrinsics{}, PanTiltServoConfig{});
  const PanTiltHead head(heads[0], PanTiltLimits{});
  const ServoOutput out = servo.update(0.0, std::nullopt, head, BallPredictor{});
  EXPECT_EQ(out.mode, TrackingMode::kLost);
  EXPECT_EQ(out.qdot, Eigen::Vector2d::Zero());
  EXPECT_NE(out.message, "");
}

TEST(PanTiltServo, HeadAtAJointLimit) {
  std::mt19937_64 rng(9);
  const auto heads = sim::BrandSceneConfig::defaultHeads();
  PanTiltLimits lim;
  lim.pan_min = -0.15;
  lim.pan_max = 0.15;  // the ball flies out of the head's reach
  const physics::BallState s0 = shot(8.0, rng);
  const LoopResult r = trackLoop(s0, heads[0], lim, true, 40, rng);
  EXPECT_TRUE(r.limit_reported);
  EXPECT_FALSE(r.non_finite);
  EXPECT_GT(r.lost_frames, 0);
}

TEST(PanTiltHead, LatencyVelocityAccelerationAndJointLimits) {
  const auto heads = sim::BrandSceneConfig::defaultHeads();
  PanTiltLimits lim;
  lim.latency = 0.01;
  lim.velocity_max = 5.0;
  lim.acceleration_max = 100.0;
  PanTiltHead head(heads[0], lim);
  ASSERT_TRUE(head.command(0.0, Eigen::Vector2d(50.0, -50.0)));
  head.advanceTo(0.0099);
  EXPECT_EQ(head.q(), Eigen::Vector2d::Zero()) << "moved before the latency";
  head.advanceTo(0.03);  // 20 ms of motion: acceleration-limited to 2 rad/s
  EXPECT_NEAR(head.qdot()(kPan), 2.0, 1e-6);
  EXPECT_NEAR(head.qdot()(kTilt), -2.0, 1e-6);
  head.advanceTo(0.2);
  EXPECT_NEAR(head.qdot()(kPan), 5.0, 1e-9) << "velocity limit";
  head.advanceTo(2.0);
  EXPECT_NEAR(head.q()(kPan), lim.pan_max, 1e-12);
  EXPECT_NEAR(head.q()(kTilt), lim.tilt_min, 1e-12);
  EXPECT_TRUE(head.atLimit(kPan));
  EXPECT_TRUE(head.atLimit(kTilt));
  EXPECT_EQ(head.qdot(), Eigen::Vector2d::Zero());
  const Eigen::Vector2d q = head.q();
  EXPECT_FALSE(head.command(2.0, Eigen::Vector2d(std::nan(""), 0)));
  head.advanceTo(2.5);
  EXPECT_EQ(head.q(), q);
  PanTiltLimits bad;
  bad.velocity_max = -1;
  EXPECT_NE(bad.validate(), "");
}

namespace {
/// Tracks s0 (flown by `truth`) through its first bounce with a predictor that flies the same
/// start state with `predicted` (its rebound a little off); returns the error [px] 8 frames
/// after the bounce, and prints the error per frame from the bounce on.
double bounceTransient(const physics::BallState& s0, const PanTiltKinematics& kin,
                       const physics::Model& truth, const physics::Model& predicted,
                       double image_rate_gain, const char* what, int preview_periods = 3,
                       double* peak = nullptr) {
  const physics::Propagator prop_true(truth), prop_pred(predicted);
  const LongLensIntrinsics K;
  PanTiltServoConfig cfg;
  cfg.image_rate_gain = image_rate_gain;
  cfg.preview_periods = preview_periods;
  PanTiltServo servo(K, cfg);
  PanTiltHead head(kin, PanTiltLimits{}, kin.aim(s0.p));
  const BallPredictor predict = [&](double t) -> std::optional<Eigen::Vector3d> {
    return prop_pred.statesAt(s0, {std::max(t, s0.t)})[0].p;
  };
  physics::FlyOptions fo;
  fo.record = false;
  const double tb = prop_true.fly(s0, fo).events.front().before.t;
  const double T = cfg.period;
  double worst = 0.0, last = 0.0;
  std::printf("%s:", what);
  for (int k = 0; s0.t + k * T < tb + 8.5 * T; ++k) {
    const double t = s0.t + k * T;
    head.advanceTo(t);
    const Eigen::Vector3d pc = head.cameraPose().inverse() * prop_true.statesAt(s0, {t})[0].p;
    const Eigen::Vector2d uv = K.project(pc);
    const ServoOutput out = servo.update(t, uv, head, predict);
    head.command(t, out.qdot);
    const double err = (uv - K.centre()).norm();
    if (t >= tb - 2.5 * T) {
      worst = std::max(worst, err);
      last = err;
      std::printf(" %+.1f:%.1f", (t - tb) / T, err);
    }
  }
  std::printf("  (max %.1f px)\n", worst);
  if (peak) *peak = worst;
  return last;
}
}  // namespace

TEST(PanTiltServo, ImageRateTakesOverFromAMispredictedRebound) {
  // The prediction's rebound off by a random 10-20 % in restitution and friction (seeded): the
  // prediction drifts off the ball after the bounce; the measured error rate brings the head
  // back within 8 frames, where the feedback alone trails it at a steady lag (rate / lambda).
  std::mt19937_64 rng(12);
  std::uniform_real_distribution<double> U(0.10, 0.20), S(-1, 1);
  const physics::Model truth = physics::preset("topspin");
  const auto layout = defaultPanTiltLayout();
  double sum_with = 0, sum_without = 0;
  for (int i = 0; i < 4; ++i) {
    physics::Model off = truth;
    off.rebound.restitution *= 1.0 + (S(rng) < 0 ? -1 : 1) * U(rng);
    off.rebound.friction *= 1.0 + (S(rng) < 0 ? -1 : 1) * U(rng);
    const physics::BallState s0 = shot(8.0, rng);
    const PanTiltKinematics kin = layout[i % 2].kinematics();
    const double with = bounceTransient(s0, kin, truth, off, 1.0, "  with the image rate");
    const double without = bounceTransient(s0, kin, truth, off, 0.0, "  feedback alone    ");
    sum_with += with;
    sum_without += without;
  }
  std::printf("mean error 8 frames after the bounce: with the image rate %.1f px, feedback alone "
              "%.1f px\n", sum_with / 4, sum_without / 4);
  EXPECT_LT(sum_with / 4, 2.0);
  EXPECT_GT(sum_without, 3 * sum_with);
}

TEST(PanTiltServo, PreviewStartsTheBounceTurnBeforeTheContact) {
  // The demo's shots (4-10 m/s, spin up to 300 rad/s, seeded), each head, a perfect prediction,
  // tracked from 15 frames before the first bounce (shots whose first bounce comes sooner are
  // left out: the head would still be acquiring the ball): the acceleration limit alone leaves the
  // head behind the turn; previewed, the turn starts before the contact.
  const physics::Model truth = physics::preset("topspin");
  const physics::Propagator prop(truth);
  const auto layout = defaultPanTiltLayout();
  sim::ShotConfig sc;
  sc.shots = 24;
  sc.seed = 4;
  std::mt19937_64 rng(4);
  std::uniform_real_distribution<double> phase(0.0, 1.0);
  sc.speed_min = 4.0;
  sc.speed_max = 10.0;
  sc.spin_max = 300.0;
  const std::vector<physics::BallState> shots = sim::generateShots(sc, truth);
  std::vector<double> with, without;
  physics::FlyOptions fo;
  fo.record = false;
  for (const physics::BallState& s : shots) {
    const double tb = prop.fly(s, fo).events.front().before.t;
    const double lead = (15.0 + phase(rng)) / 120.0;  // the contact at any phase of a frame
    if (tb - s.t < lead) continue;  // a serve's first bounce: the head would still be acquiring
    const physics::BallState s0 = prop.statesAt(s, {tb - lead})[0];
    for (int h = 0; h < 2; ++h) {
      const PanTiltKinematics kin = layout[h].kinematics();
      double a = 0, b = 0;
      bounceTransient(s0, kin, truth, truth, 1.0, "  previewed", 2, &a);
      bounceTransient(s0, kin, truth, truth, 1.0, "  reactive ", 0, &b);
      with.push_back(a);
      without.push_back(b);
    }
  }
  const double max_with = *std::max_element(with.begin(), with.end());
  const double max_without = *std::max_element(without.begin(), without.end());
  double sum_with = 0, sum_without = 0;
  for (size_t i = 0; i < with.size(); ++i) sum_with += with[i], sum_without += without[i];
  std::printf("%zu bounces, peak error from 2 frames before the contact: previewed max %.1f, mean "
              "%.1f px; reactive max %.1f, mean %.1f px\n", with.size(), max_with,
              sum_with / with.size(), max_without, sum_without / without.size());
  ASSERT_GE(with.size(), 16u);
  EXPECT_LE(max_with, 10.0);
  EXPECT_LT(max_with, 0.8 * max_without);
  EXPECT_LT(sum_with, sum_without);
}
