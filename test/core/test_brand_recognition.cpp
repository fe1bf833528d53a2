// Brand recognition (001 eq 5-6) on rendered long-lens views of a spinning ball under uneven
// light: position error [px] against the projected brand centre, misses, false hits; the
// plain ball; blurred frames; bad input.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "topspin/sim/brand_render.h"
#include "topspin/vision/brand_pose.h"
#include "topspin/vision/brand_recognition.h"
#include "topspin/pantilt/pan_tilt.h"

using namespace topspin;
using namespace topspin::vision;
using namespace topspin::pantilt;

namespace {

struct Counts {
  std::vector<double> err_px;
  int visible = 0, misses = 0, hidden = 0, false_hits = 0, found = 0, frames = 0;
};

/// Sequences of `frames` frames at 120 fps of random balls (spin 60-600 rad/s, random axes)
/// seen by a head at a random distance; the recogniser runs over each sequence.
Counts runSequences(sim::BrandRenderConfig cfg, int sequences, int frames, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> U(-1, 1);
  Counts c;
  for (int s = 0; s < sequences; ++s) {
    Eigen::Isometry3d base = Eigen::Isometry3d::Identity();
    base.translation() = Eigen::Vector3d(-1.3, -1.3, 1.0);
    base.linear() = Eigen::AngleAxisd(M_PI / 4, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    const PanTiltKinematics kin(base);
    sim::BallPose pose;
    pose.p = Eigen::Vector3d(0.6 * U(rng), 0.5 * U(rng), 0.25 + 0.1 * U(rng));
    pose.v = Eigen::Vector3d(-6 + 2 * U(rng), U(rng), U(rng));
    pose.w = Eigen::Vector3d(U(rng), U(rng), U(rng)).normalized() * (330 + 270 * U(rng));
    pose.q_table_body = Eigen::Quaterniond::UnitRandom();
    BrandRecognizer rec;
    for (int f = 0; f < frames; ++f) {
      const Eigen::Isometry3d T = kin.cameraPose(kin.aim(pose.p));
      const cv::Mat img = sim::renderBrandView(cfg, T, pose, &rng);
      const Eigen::Vector3d ball_cam = T.inverse() * pose.p;
      const Eigen::Vector2d bpx = cfg.camera.project(ball_cam);
      BallImage ball;
      const double r_px = cfg.camera.fx * cfg.radius / ball_cam.z();
      const bool located = locateBall(img, {bpx.x() + 2, bpx.y() - 2, r_px}, 2.5 * r_px, &ball);
      if (cfg.exposure < 1e-3) {
        EXPECT_TRUE(located);
      }
      const BrandDetection d = rec.process(img, ball);
      const BrandProjection truth = projectBrand(cfg.camera, T.linear(), ball_cam,
                                                 pose.q_table_body * cfg.brand.dir_body, cfg.radius);
      ++c.frames;
      if (d.found) ++c.found;
      if (cfg.brand.printed && truth.cos_view > 0.7) {
        ++c.visible;
        if (!d.found) ++c.misses;
        else c.err_px.push_back((Eigen::Vector2d(d.u, d.v) - truth.pixel).norm());
      }
      // The whole printed disc is on the far side (or there is no brand at all).
      if (!cfg.brand.printed || truth.cos_view < -std::sin(cfg.brand.angular_radius) - 0.05) {
        ++c.hidden;
        if (d.found) ++c.false_hits;
      }
      pose.p += pose.v / 120.0;
      pose.q_table_body = sim::spinOrientation(pose.q_table_body, pose.w, 1 / 120.0);
    }
  }
  return c;
}

double quantile(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  return v[static_cast<size_t>(q * (v.size() - 1))];
}

}  // namespace

TEST(BrandRecognition, RenderedCropsPositionMissesFalseHits) {
  const Counts c = runSequences(sim::BrandRenderConfig{}, 40, 6, 21);
  ASSERT_GT(c.visible, 25);
  ASSERT_GT(c.hidden, 25);
  const double med = quantile(c.err_px, 0.5), p95 = quantile(c.err_px, 0.95);
  RecordProperty("median_error_px", std::to_string(med));
  std::printf("brand position error: median %.2f px, p95 %.2f px over %zu; misses %d of %d; "
              "false hits %d of %d\n", med, p95, c.err_px.size(), c.misses, c.visible,
              c.false_hits, c.hidden);
  EXPECT_LT(med, 0.8);
  EXPECT_LT(p95, 2.0);
  EXPECT_LE(c.misses, c.visible / 10);
  EXPECT_EQ(c.false_hits, 0);
}

TEST(BrandRecognition, PlainBallGivesNoBrand) {
  sim::BrandRenderConfig cfg;
  cfg.brand.printed = false;
  const Counts c = runSequences(cfg, 10, 5, 4);
  EXPECT_EQ(c.found, 0) << "false hits on a ball without a brand";
  EXPECT_EQ(c.hidden, c.frames);
}

TEST(BrandRecognition, BlurredFramesAreRefusedOrStillRight) {
  sim::BrandRenderConfig cfg;
  cfg.exposure = 2.5e-3;  // 2.5 ms shutter: the brand smears 0.2-2 rad, the ball 15 mm
  cfg.blur_samples = 16;
  const Counts blurred = runSequences(cfg, 20, 5, 9);
  const Counts sharp = runSequences(sim::BrandRenderConfig{}, 20, 5, 9);
  std::printf("found: sharp %d, blurred %d of %d frames\n", sharp.found, blurred.found,
              blurred.frames);
  EXPECT_LT(blurred.found * 2, sharp.found);
  EXPECT_EQ(blurred.false_hits, 0);
}

TEST(BrandRecognition, BadInputIsRefusedWithAReason) {
  BrandRecognizer rec;
  const BallImage ball{320, 240, 25};
  BrandDetection d = rec.process(cv::Mat(), ball);
  EXPECT_FALSE(d.found);
  EXPECT_NE(d.reason, "");
  d = rec.process(cv::Mat(480, 640, CV_8UC3, cv::Scalar(100, 100, 100)), ball);
  EXPECT_FALSE(d.found);
  EXPECT_NE(d.reason.find("8-bit"), std::string::npos);
  const cv::Mat gray(480, 640, CV_8UC1, cv::Scalar(40));
  d = rec.process(gray, BallImage{std::nan(""), 240, 25});
  EXPECT_FALSE(d.found);
  d = rec.process(gray, BallImage{5000, 240, 25});
  EXPECT_EQ(d.reason, "ball out of view");
  BallImage found;
  EXPECT_FALSE(locateBall(gray, ball, 60, &found)) << "a flat image has no ball";
  EXPECT_FALSE(locateBall(cv::Mat(), ball, 60, &found));
  BrandRecognitionConfig bad;
  bad.alpha = 2.0;
  EXPECT_NE(bad.validate(), "");
  EXPECT_EQ(BrandRecognitionConfig{}.validate(), "");
}
