// The simulated pan-tilt heads (sim::PanTiltRig): commands are validated (size, finite, stale,
// future) and act after the latency within the limits; the ball's orientation follows the true
// spin; the long-lens view shows the ball where the head's pose projects it; a tracker's model
// of the head (PanTiltHead::sync) follows a measured joint state.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include <opencv2/imgproc.hpp>

#include "topspin/sim/pan_tilt_rig.h"
#include "topspin/vision/brand_recognition.h"
#include "topspin/pantilt/sight_line_predictor.h"

using namespace topspin;

namespace {
physics::BallState ballAt(double t, const Eigen::Vector3d& p, const Eigen::Vector3d& w) {
  physics::BallState s;
  s.t = t;
  s.p = p;
  s.v = Eigen::Vector3d(-5, 0, 0);
  s.w = w;
  return s;
}
}  // namespace

TEST(PanTiltRig, CommandsAreValidated) {
  sim::PanTiltRig rig{sim::PanTiltRigConfig()};
  ASSERT_EQ(rig.size(), 2u);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_NE(rig.command(0, 1.0, 1.0, {1.0}), "");
  EXPECT_NE(rig.command(0, 1.0, 1.0, {1.0, nan}), "");
  EXPECT_NE(rig.command(0, 1.0, 0.5, {1.0, 0.0}).find("stale"), std::string::npos);
  EXPECT_NE(rig.command(0, 1.0, 2.0, {1.0, 0.0}).find("future"), std::string::npos);
  EXPECT_NE(rig.command(5, 1.0, 1.0, {1.0, 0.0}), "");
  // None of them moved the head.
  const Eigen::Vector2d q0 = rig.head(0).q();
  rig.advanceTo(1.5, nullptr);
  EXPECT_LT((rig.head(0).q() - q0).norm(), 1e-12);
}

TEST(PanTiltRig, CommandActsAfterTheLatencyWithinTheLimits) {
  std::mt19937_64 rng(21);
  std::uniform_real_distribution<double> U(0.5, 3.0);
  sim::PanTiltRigConfig c;
  c.limits.latency = 0.005 + 0.01 * std::uniform_real_distribution<double>(0, 1)(rng);
  c.trigger_offset = {0.0, 0.0};  // head 1 advanced to each call's time
  c.trigger_jitter.clear();       // uniform frames
  sim::PanTiltRig rig(c);
  const double rate = U(rng);  // [rad/s]
  rig.advanceTo(1.0, nullptr);
  const Eigen::Vector2d q0 = rig.head(1).q();
  ASSERT_EQ(rig.command(1, 1.0, 1.0, {rate, 0.0}), "");
  rig.advanceTo(1.0 + 0.9 * c.limits.latency, nullptr);
  EXPECT_LT((rig.head(1).q() - q0).norm(), 1e-12) << "moved before the latency";
  rig.advanceTo(1.2, nullptr);
  // Accelerates at the limit to `rate`, then holds it.
  const double ramp = rate / c.limits.acceleration_max;
  const double expect = rate * (0.2 - c.limits.latency - ramp) + 0.5 * rate * ramp;
  EXPECT_NEAR(rig.head(1).q()(pantilt::kPan) - q0(pantilt::kPan), expect, 2e-3);
  EXPECT_NEAR(rig.head(1).qdot()(pantilt::kPan), rate, 1e-9);
  // Far too fast a command is held to the velocity limit; a joint stops at its limit.
  ASSERT_EQ(rig.command(1, 1.2, 1.2, {0.0, 1e3}), "");
  rig.advanceTo(1.6, nullptr);
  EXPECT_NEAR(rig.head(1).q()(pantilt::kTilt), c.limits.tilt_max, 1e-12);
  EXPECT_TRUE(rig.head(1).atLimit(pantilt::kTilt));
  EXPECT_TRUE(rig.head(1).q().allFinite());
}

TEST(PanTiltRig, BallOrientationFollowsTheTrueSpin) {
  std::mt19937_64 rng(3);
  std::normal_distribution<double> g(0, 1);
  const Eigen::Vector3d w = Eigen::Vector3d(g(rng), g(rng), g(rng)).normalized() * 200.0;
  sim::PanTiltRig rig{sim::PanTiltRigConfig()};
  const double dt = 1.0 / 120;
  for (int k = 0; k <= 12; ++k) {
    const physics::BallState s = ballAt(1.0 + k * dt, Eigen::Vector3d(0, 0, 0.3), w);
    rig.advanceTo(s.t, &s);
  }
  const Eigen::Quaterniond expected(Eigen::AngleAxisd(w.norm() * 12 * dt, w.normalized()));
  EXPECT_LT(rig.ballOrientation().angularDistance(expected), 1e-9);
}

TEST(PanTiltRig, ViewShowsTheBallWhereTheHeadPointsIt) {
  sim::PanTiltRigConfig c;
  c.trigger_offset = {0.0, 0.0};  // both heads expose at the frame (one call)
  c.trigger_jitter.clear();
  sim::PanTiltRig rig{c};
  std::mt19937_64 rng(9);
  const physics::BallState s = ballAt(1.0, Eigen::Vector3d(0, 0, 0.25), Eigen::Vector3d(0, -100, 0));
  rig.advanceTo(1.0, &s);  // the heads start aimed at (0, 0, 0.25)
  for (size_t h = 0; h < rig.size(); ++h) {
    ASSERT_TRUE(rig.inView(h));
    const Eigen::Vector2d px = *rig.ballPixel(h);
    EXPECT_LT((px - rig.config().render.camera.centre()).norm(), 1e-6);
    const cv::Mat img = rig.render(h, &rng);
    vision::BallImage found;
    ASSERT_TRUE(vision::locateBall(img, {px.x() + 15, px.y() - 10, 20.0, 1.0}, 100, &found));
    EXPECT_LT(std::hypot(found.u - px.x(), found.v - px.y()), 1.5);
  }
  // A ball behind a head, or far to the side, is not in its view.
  const physics::BallState off = ballAt(1.1, Eigen::Vector3d(0, 3.0, 0.25), Eigen::Vector3d::Zero());
  rig.advanceTo(1.1, &off);
  EXPECT_FALSE(rig.inView(0));
  EXPECT_FALSE(rig.inView(1));
  rig.advanceTo(1.2, nullptr);
  EXPECT_FALSE(rig.inView(0));
  EXPECT_FALSE(rig.ballPixel(0).has_value());
}

TEST(PanTiltRig, StaggeredHeadExposesBetweenFrames) {
  // Random offset, spin and flight (seeded): head 1 films the ball at its own trigger time.
  std::mt19937_64 rng(17);
  std::uniform_real_distribution<double> u(0.1, 0.9);
  sim::PanTiltRigConfig c;
  const double off = u(rng);
  c.trigger_offset = {0.0, off};
  c.trigger_jitter.clear();  // uniform frames (JitterDelaysAlternateFrames below)
  sim::PanTiltRig rig{c};
  EXPECT_DOUBLE_EQ(rig.triggerOffset(1), off);
  const double T = 1.0 / 120;
  const Eigen::Vector3d w = Eigen::Vector3d(u(rng), -u(rng), u(rng)).normalized() * 500.0;
  // A parabola (constant acceleration): the cubic interpolation is exact.
  auto at = [&](double t) {
    physics::BallState s = ballAt(t, Eigen::Vector3d(0.4 - 5 * (t - 1), 0.1, 0.25 - 2 * (t - 1) * (t - 1)), w);
    s.v = Eigen::Vector3d(-5, 0, -4 * (t - 1));
    return s;
  };
  const physics::BallState a = at(1.0), b = at(1.0 + T);
  rig.advanceTo(a.t, &a);
  EXPECT_DOUBLE_EQ(rig.exposureTime(0), a.t);
  EXPECT_TRUE(std::isnan(rig.exposureTime(1))) << "no exposure before a frame interval";
  EXPECT_FALSE(rig.ballPixel(1).has_value());
  rig.advanceTo(b.t, &b);
  const double th = a.t + off * T;
  EXPECT_NEAR(rig.exposureTime(1), th, 1e-12);
  EXPECT_NEAR(rig.head(1).time(), th, 1e-12);
  EXPECT_NEAR(rig.head(0).time(), b.t, 1e-12);
  // Its view shows the ball where it is at th, not at the frame.
  const Eigen::Vector3d pc = rig.head(1).cameraPose().inverse() * at(th).p;
  ASSERT_TRUE(rig.ballPixel(1).has_value());
  EXPECT_LT((*rig.ballPixel(1) - rig.config().render.camera.project(pc)).norm(), 1e-6);
  const Eigen::Vector3d pb = rig.head(1).cameraPose().inverse() * b.p;
  EXPECT_GT((*rig.ballPixel(1) - rig.config().render.camera.project(pb)).norm(), 1.0);
  // Across a bounce (v_z from down to up) the staggered head has no truth: no ball.
  physics::BallState up = at(1.0 + 2 * T);
  up.v.z() = 3.0;
  rig.advanceTo(up.t, &up);
  EXPECT_FALSE(rig.ballPixel(1).has_value());
  EXPECT_TRUE(rig.ballPixel(0).has_value());
  // Bad offsets are refused by name.
  for (const std::vector<double>& bad : {std::vector<double>{0.0, 1.0}, {0.0, -0.1},
                                         {0.0, 0.5, 0.5}}) {
    sim::PanTiltRigConfig x;
    x.trigger_offset = bad;
    EXPECT_NE(x.validate().find("trigger_offset"), std::string::npos);
  }
}

TEST(PanTiltHeadSync, FollowsTheMeasuredStateAndKeepsCommandsInFlight) {
  const pantilt::PanTiltKinematics kin = sim::PanTiltRigConfig().heads[0];
  pantilt::PanTiltLimits lim;
  pantilt::PanTiltHead real(kin, lim), model(kin, lim);
  real.command(0.0, Eigen::Vector2d(2.0, -1.0));
  model.command(0.0, Eigen::Vector2d(2.0, -1.0));
  real.advanceTo(0.05);
  model.sync(0.05, real.q(), real.qdot());
  real.command(0.05, Eigen::Vector2d(-1.0, 0.5));
  model.command(0.05, Eigen::Vector2d(-1.0, 0.5));
  const Eigen::Vector2d predicted = model.predictQ(0.1);
  real.advanceTo(0.1);
  EXPECT_LT((predicted - real.q()).norm(), 1e-9);
  // A measurement beyond a limit is clamped and reads as at the limit.
  model.sync(0.2, Eigen::Vector2d(0.0, lim.tilt_max + 0.1), Eigen::Vector2d::Zero());
  EXPECT_TRUE(model.atLimit(pantilt::kTilt));
  EXPECT_DOUBLE_EQ(model.q()(pantilt::kTilt), lim.tilt_max);
}

TEST(SightLinePredictor, ExtrapolatesTheLineOfSightOverTheLatency) {
  // A ball in free flight seen by a head that follows it; the predictor, given the true depth
  // with a random error, extrapolates the ball's direction 12 ms ahead to within a pixel.
  std::mt19937_64 rng(31);
  std::normal_distribution<double> g(0, 1);
  const pantilt::PanTiltKinematics kin = sim::PanTiltRigConfig().heads[0];
  const vision::LongLensIntrinsics K;
  pantilt::SightLinePredictor pred;
  const Eigen::Vector3d p0(1.2, 0.2, 0.35), v0(-7.0, -0.5, 1.0);
  auto ball = [&](double t) { return Eigen::Vector3d(p0 + v0 * t - Eigen::Vector3d(0, 0, 4.905 * t * t)); };
  const double depth_error = 0.05 * g(rng);  // [m]
  for (int k = 0; k < 3; ++k) {
    const double t = k / 120.0;
    const Eigen::Isometry3d T = kin.cameraPose(kin.aim(ball(t)) + Eigen::Vector2d(0.002, -0.001));
    const Eigen::Vector3d pc = T.inverse() * ball(t);
    const Eigen::Vector2d px = K.project(pc) + 0.2 * Eigen::Vector2d(g(rng), g(rng));
    pred.add(t, T, K, px, (ball(t) - T.translation()).norm() + depth_error);
  }
  const double ahead = 2 / 120.0 + 0.012;
  const auto p = pred.predict(ahead);
  ASSERT_TRUE(p.has_value());
  const Eigen::Isometry3d T = kin.cameraPose(kin.aim(ball(ahead)));
  const Eigen::Vector2d err = K.project(T.inverse() * *p) - K.centre();
  EXPECT_LT(err.norm(), 3.0) << "depth error " << depth_error << " m";
  // A gap breaks the line; beyond the horizon there is no prediction.
  EXPECT_FALSE(pred.predict(ahead + 0.2).has_value());
  pred.add(1.0, T, K, K.centre(), 2.0);
  EXPECT_FALSE(pred.predict(1.005).has_value());
}

TEST(PanTiltRig, JitterDelaysAlternateFrames) {
  // Random offset and jitter (seeded): frame n of head h is exposed at (n + offset_h -
  // jitter[n mod 2]) T, never after the call (frame spacings (1 ± jitter) T).
  std::mt19937_64 rng(23);
  const double off = std::uniform_real_distribution<double>(0.2, 0.6)(rng);
  const double jit = std::uniform_real_distribution<double>(0.05, off)(rng);
  sim::PanTiltRigConfig c;
  c.trigger_offset = {0.0, off};
  c.trigger_jitter = {0.0, jit};
  ASSERT_EQ(c.validate(), "");
  sim::PanTiltRig rig{c};
  const double T = 1.0 / 120;
  rig.advanceTo(1.0, nullptr);  // frame 0: not jittered
  EXPECT_DOUBLE_EQ(rig.exposureTime(0), 1.0);
  rig.advanceTo(1.0 + T, nullptr);  // frame 1: jittered
  EXPECT_NEAR(rig.exposureTime(0), 1.0 + (1 - jit) * T, 1e-12);
  EXPECT_NEAR(rig.exposureTime(1), 1.0 + (off - jit) * T, 1e-12);
  rig.advanceTo(1.0 + 2 * T, nullptr);  // frame 2: not
  EXPECT_NEAR(rig.exposureTime(0), 1.0 + 2 * T, 1e-12);
  EXPECT_NEAR(rig.exposureTime(1), 1.0 + (1 + off) * T, 1e-12);
  rig.advanceTo(1.0 + 3 * T, nullptr);  // frame 3: jittered
  EXPECT_NEAR(rig.exposureTime(0), 1.0 + (3 - jit) * T, 1e-12);
  for (std::size_t h = 0; h < 2; ++h) EXPECT_LE(rig.head(h).time(), 1.0 + 3 * T);
  // A jitter above a staggered head's offset would put its frame before the previous call.
  c.trigger_jitter = {0.0, off + 0.01};
  EXPECT_NE(c.validate().find("trigger_jitter"), std::string::npos);
  c.trigger_jitter = {-0.1};
  EXPECT_NE(c.validate().find("trigger_jitter"), std::string::npos);
}
