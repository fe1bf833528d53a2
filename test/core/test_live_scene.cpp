// The real-time scene: shots follow one another with a pause, frames carry the true state and
// a noisy measurement, and a counted run finishes.
#include <gtest/gtest.h>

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
