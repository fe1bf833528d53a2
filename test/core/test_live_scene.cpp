// The real-time scene: shots follow one another with a pause, frames carry the true state and
// a noisy measurement, and a counted run finishes.
#include <gtest/gtest.h>

#include <random>

#include "topspin/sim/live_scene.h"

using namespace topspin;

TEST(LiveScene, ShotsFollowEachOtherAndMatchTheirTruth) {
  const physics::Model model = physics::loadModel("topspin");
  sim::ShotConfig shots;
  shots.shots = 3;
  shots.seed = 5;
  shots.spin_max = 300;
  sim::MeasurementConfig meas;
  meas.noise_sigma = 0.002;
  sim::LiveScene scene(model, shots, meas, 0.3, 100.0);
  int new_shots = 0, frames = 0;
  double sum_sq = 0.0;
  bool finished = false;
  double prev_end = 0.0;
  for (double t = 99.0; t < 120.0 && !finished; t += 1.0 / 150) {
    const sim::LiveFrame f = scene.frameAt(t);
    finished = f.finished;
    if (!f.in_shot) continue;
    if (f.new_shot) {
      ++new_shots;
      EXPECT_NEAR(scene.truth().initial.t, t, 1e-12);
      if (new_shots > 1) {
        EXPECT_GE(t - prev_end, 0.3 - 1e-9);
      }
      ASSERT_TRUE(scene.truth().has_bounce);
      ASSERT_TRUE(scene.truth().has_hit);
      EXPECT_GT(scene.truth().bounce.before.t, t);
      prev_end = scene.shotEnd();
    }
    EXPECT_LE(t, scene.shotEnd() + 1e-9);
    sum_sq += (f.measured - f.truth.p).squaredNorm();
    ++frames;
    // The true state is on the flight: at the bounce time it is at contact height.
    const double tb = scene.truth().bounce.before.t;
    if (std::abs(t - tb) < 1e-3) {
      EXPECT_NEAR(f.truth.p.z(), 0.02, 0.01);
    }
  }
  EXPECT_TRUE(finished);
  EXPECT_EQ(new_shots, 3);
  EXPECT_GT(frames, 100);
  EXPECT_NEAR(std::sqrt(sum_sq / (3.0 * frames)), 0.002, 0.0004);
}

TEST(LiveScene, DropsAndOutliersAtTheRequestedRate) {
  const physics::Model model = physics::loadModel("topspin");
  sim::ShotConfig shots;
  shots.shots = 0;
  sim::MeasurementConfig meas;
  meas.drop_prob = 0.2;
  meas.outlier_prob = 0.1;
  sim::LiveScene scene(model, shots, meas, 0.0, 0.0);
  int n = 0, drops = 0, outliers = 0;
  for (double t = 0.0; t < 20.0; t += 1.0 / 150) {
    const sim::LiveFrame f = scene.frameAt(t);
    EXPECT_FALSE(f.finished);
    if (!f.in_shot) continue;
    ++n;
    drops += f.dropped;
    outliers += f.outlier;
  }
  EXPECT_GT(scene.shotsStarted(), 20) << "an uncounted scene keeps drawing shots";
  EXPECT_NEAR(drops / double(n), 0.2, 0.03);
  EXPECT_NEAR(outliers / double(n), 0.1, 0.03);
}

TEST(LiveScene, RefusesBadConfiguration) {
  const physics::Model model = physics::loadModel("topspin");
  sim::ShotConfig shots;
  sim::MeasurementConfig meas;
  meas.rate_hz = 0;
  EXPECT_THROW(sim::LiveScene(model, shots, meas, 0.1, 0.0), std::runtime_error);
  meas = sim::MeasurementConfig();
  EXPECT_THROW(sim::LiveScene(model, shots, meas, -1.0, 0.0), std::runtime_error);
}

TEST(LiveScene, TrueSpinAndVelocityJumpAtTheBounceWithoutABlend) {
  // The truth is interpolated on a 0.5 ms grid; in the cell holding the bounce the spin and
  // the velocity are the side's (before or after the contact), never a mix that is neither
  // (a frame next to the bounce once carried a third of the jump, and the demo scored a correct
  // pre-bounce spin against it). Times in the cell at random (seeded).
  const physics::Model model = physics::loadModel("topspin");
  sim::ShotConfig shots;
  shots.shots = 4;
  shots.seed = 8;
  shots.spin_min = 100;
  shots.spin_max = 300;
  sim::LiveScene scene(model, shots, sim::MeasurementConfig(), 0.3, 0.0);
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> U(-0.0005, 0.0005);
  int checked = 0;
  bool finished = false;
  for (double t = 0.0; t < 30.0 && !finished; t += 1.0 / 150) {
    const sim::LiveFrame f = scene.frameAt(t);
    finished = f.finished;
    if (!f.new_shot) continue;
    const sim::ShotTruth& tr = scene.truth();
    ASSERT_TRUE(tr.has_bounce);
    const Eigen::Vector3d w0 = tr.bounce.before.w, w1 = tr.bounce.after.w;
    ASSERT_GT((w1 - w0).norm(), 1.0);  // the bounce changes the spin
    for (int k = 0; k < 50; ++k) {
      const double tt = tr.bounce.before.t + U(rng);
      const physics::BallState s = scene.stateAt(tt);
      const Eigen::Vector3d& side = tt < tr.bounce.before.t ? w0 : w1;
      EXPECT_LT((s.w - side).norm(), 0.05 * (w1 - w0).norm()) << "t - t_bounce " << tt - tr.bounce.before.t;
      EXPECT_EQ(s.v.z() < 0, tt < tr.bounce.before.t);
      ++checked;
    }
  }
  EXPECT_EQ(checked, 200);
}
