// The position-vision pipeline on rendered sequences with known truth: triangulation error,
// detection rate, false detections on frames without a ball, two balls, bad images.
#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/imgproc.hpp>
#include <random>

#include "topspin/sim/scene.h"
#include "topspin/vision/stereo_pipeline.h"
#include "vision_fixture.h"

namespace topspin {
namespace {

using vision::FrameStatus;

struct SequenceStats {
  int frames = 0, visible = 0, detected = 0, observations_when_hidden = 0;
  double sq_err = 0.0, max_err = 0.0;
  double rmse() const { return detected ? std::sqrt(sq_err / detected) : NAN; }
};

SequenceStats runShots(int shots, std::uint64_t seed, bool learn_background) {
  const sim::SceneRenderer& renderer = test::defaultRenderer();
  const physics::Model model = physics::preset("topspin");
  const physics::Propagator prop(model);
  sim::ShotConfig sc;
  sc.shots = shots;
  sc.seed = seed;
  const auto starts = sim::generateShots(sc, model);
  std::mt19937_64 rng(seed * 7 + 1);
  SequenceStats st;
  for (const auto& s0 : starts) {
    vision::StereoPipeline pipe(renderer.cameras());
    if (!learn_background)
      for (std::size_t i = 0; i < renderer.cameras().size(); ++i) {
        std::vector<std::vector<Eigen::Vector3d>> none;
        pipe.setBackground(i, renderer.renderCamera(i, none, rng));
      }
    const sim::ShotTruth truth = sim::flyShot("s", s0, model);
    const double t_end = truth.hit.before.t + 0.03;
    for (const auto& f : sim::renderFlight(renderer, prop, s0, t_end, 150.0, rng)) {
      const auto res = pipe.process(f.stamp, f.images, {"bgr8", "bgr8"});
      ++st.frames;
      const bool vis = test::visibleInAll(renderer.cameras(), f.truth, 4.0);
      if (!vis) {
        if (res.status == FrameStatus::kObservation &&
            (res.observation.position - f.truth).norm() > 0.02)
          ++st.observations_when_hidden;
        continue;
      }
      ++st.visible;
      if (res.status != FrameStatus::kObservation) continue;
      ++st.detected;
      const double e = (res.observation.position - f.truth).norm();
      st.sq_err += e * e;
      st.max_err = std::max(st.max_err, e);
    }
  }
  return st;
}

TEST(VisionRendered, TriangulationErrorAndDetectionRateOnDefaultScene) {
  const SequenceStats st = runShots(3, 11, false);
  std::printf("frames %d visible %d detected %d rmse %.2f mm max %.2f mm\n", st.frames,
              st.visible, st.detected, st.rmse() * 1e3, st.max_err * 1e3);
  ASSERT_GT(st.visible, 100);
  EXPECT_GE(st.detected, 0.97 * st.visible);
  EXPECT_LE(st.rmse(), 0.002);  // issue 6 target: RMSE <= 2 mm on the default scene
  EXPECT_LE(st.max_err, 0.01);
  EXPECT_EQ(st.observations_when_hidden, 0);
}

TEST(VisionRendered, LearnsTheBackgroundFromTheSequenceItself) {
  const SequenceStats st = runShots(1, 23, true);
  ASSERT_GT(st.visible, 40);
  EXPECT_GE(st.detected, 0.9 * st.visible);
  EXPECT_LE(st.rmse(), 0.002);
  EXPECT_EQ(st.observations_when_hidden, 0);
}

/// A pipeline whose background models were set from noisy empty frames.
vision::StereoPipeline readyPipeline(std::mt19937_64& rng) {
  const sim::SceneRenderer& renderer = test::defaultRenderer();
  vision::StereoPipeline pipe(renderer.cameras());
  for (std::size_t i = 0; i < renderer.cameras().size(); ++i)
    pipe.setBackground(i, renderer.renderCamera(i, {}, rng));
  return pipe;
}

const std::vector<std::string> kBgr = {"bgr8", "bgr8"};

TEST(VisionRendered, NoFalseDetectionsOnFramesWithoutABall) {
  const sim::SceneRenderer& renderer = test::defaultRenderer();
  std::mt19937_64 rng(31);
  vision::StereoPipeline pipe(renderer.cameras());  // learns from the first frame
  int observations = 0, candidates = 0;
  for (int k = 0; k < 40; ++k) {
    const auto res = pipe.process(k / 150.0, renderer.render({}, rng), kBgr);
    if (res.status == vision::FrameStatus::kObservation) ++observations;
    for (const auto& d : res.detections) candidates += static_cast<int>(d.candidates.size());
    if (k > 0) {
      EXPECT_EQ(res.status, vision::FrameStatus::kNoBall) << res.message;
    }
  }
  EXPECT_EQ(observations, 0);
  EXPECT_EQ(candidates, 0) << "static clutter (a spare ball on the floor) or noise detected";
}

TEST(VisionRendered, TwoBallsGiveNoObservationAndTheTrackRecovers) {
  const sim::SceneRenderer& renderer = test::defaultRenderer();
  std::mt19937_64 rng(41);
  auto pipe = readyPipeline(rng);
  std::uniform_real_distribution<double> u(-1, 1);
  const Eigen::Vector3d a(0.8 * u(rng), 0.5 * u(rng), 0.3), b(-0.6, -0.4 * a.y(), 0.4);
  const auto two = pipe.process(0.0, renderer.render({{a}, {b}}, rng), kBgr);
  EXPECT_EQ(two.status, vision::FrameStatus::kAmbiguous) << two.message;
  EXPECT_NE(two.message.find("stereo_left"), std::string::npos) << two.message;
  const auto one = pipe.process(0.01, renderer.render({{a}}, rng), kBgr);
  ASSERT_EQ(one.status, vision::FrameStatus::kObservation) << one.message;
  EXPECT_LT((one.observation.position - a).norm(), 0.004);
}

TEST(VisionRendered, BadImagesAreRefusedAndLoseNothing) {
  const sim::SceneRenderer& renderer = test::defaultRenderer();
  std::mt19937_64 rng(51);
  auto pipe = readyPipeline(rng);
  const Eigen::Vector3d p(0.3, 0.2, 0.25);
  auto good = renderer.render({{p}}, rng);
  struct Case {
    std::vector<cv::Mat> images;
    std::vector<std::string> enc;
    std::string needle;
  };
  cv::Mat small;
  cv::resize(good[0], small, cv::Size(320, 240));
  cv::Mat gray;
  cv::cvtColor(good[1], gray, cv::COLOR_BGR2GRAY);
  const std::vector<Case> cases = {
      {{small, good[1]}, kBgr, "320x240"},
      {{good[0], gray}, {"bgr8", "mono8"}, "mono8"},
      {{good[0], cv::Mat()}, kBgr, "empty"},
      {{good[0]}, {"bgr8"}, "1 images for 2 cameras"},
      {{good[0], gray}, {"bgr8", "bgr8"}, "3-channel"},
  };
  double t = 0.0;
  for (const auto& c : cases) {
    const auto r = pipe.process(t += 0.01, c.images, c.enc);
    EXPECT_EQ(r.status, vision::FrameStatus::kBadImage);
    EXPECT_NE(r.message.find(c.needle), std::string::npos) << r.message;
  }
  const auto ok = pipe.process(t += 0.01, good, kBgr);
  ASSERT_EQ(ok.status, vision::FrameStatus::kObservation) << ok.message;
  EXPECT_LT((ok.observation.position - p).norm(), 0.004);
  const auto back = pipe.process(t - 0.005, good, kBgr);
  EXPECT_EQ(back.status, vision::FrameStatus::kOutOfOrder);
  // The same scene as RGB works too.
  std::vector<cv::Mat> rgb(2);
  for (int i = 0; i < 2; ++i) cv::cvtColor(good[i], rgb[i], cv::COLOR_BGR2RGB);
  const auto r = pipe.process(t += 0.01, rgb, {"rgb8", "rgb8"});
  ASSERT_EQ(r.status, vision::FrameStatus::kObservation) << r.message;
  EXPECT_LT((r.observation.position - p).norm(), 0.004);
}

TEST(VisionRendered, RegionOfInterestFollowsTheBallAndElongatedBlobsAreRejected) {
  const sim::SceneRenderer& renderer = test::defaultRenderer();
  const physics::Propagator prop(physics::preset("topspin"));
  std::mt19937_64 rng(61);
  auto pipe = readyPipeline(rng);
  physics::BallState s0;
  s0.p = Eigen::Vector3d(1.2, 0.3, 0.3);
  s0.v = Eigen::Vector3d(-6.0, -0.4, 1.0);
  int roi_frames = 0, frames = 0, obs = 0;
  for (auto& f : sim::renderFlight(renderer, prop, s0, 0.25, 150.0, rng)) {
    // An orange stick (ball-coloured but far from round) appears in the left image.
    cv::line(f.images[0], cv::Point(40, 400), cv::Point(90, 440), cv::Scalar(20, 110, 240), 3);
    const auto r = pipe.process(f.stamp, f.images, kBgr);
    ++frames;
    if (r.status != vision::FrameStatus::kObservation) continue;
    ++obs;
    EXPECT_LT((r.observation.position - f.truth).norm(), 0.006);
    if (r.roi_hits == 2) ++roi_frames;
  }
  EXPECT_GE(obs, frames - 1);
  EXPECT_GE(roi_frames, obs - 3) << "after two observations the ROI should find the ball";
}

TEST(VisionRendered, ACameraThatStopsProducesNoWrongObservation) {
  const sim::SceneRenderer& renderer = test::defaultRenderer();
  const physics::Propagator prop(physics::preset("topspin"));
  std::mt19937_64 rng(71);
  auto pipe = readyPipeline(rng);
  physics::BallState s0;
  s0.p = Eigen::Vector3d(1.0, -0.2, 0.3);
  s0.v = Eigen::Vector3d(-5.0, 0.3, 1.2);
  const auto frames = sim::renderFlight(renderer, prop, s0, 0.3, 150.0, rng);
  // The right camera freezes at a random frame and keeps sending that image.
  const std::size_t stop = 5 + rng() % 10;
  int wrong = 0, observations_after = 0;
  for (std::size_t k = 0; k < frames.size(); ++k) {
    std::vector<cv::Mat> images = frames[k].images;
    if (k > stop) images[1] = frames[stop].images[1];
    const auto r = pipe.process(frames[k].stamp, images, kBgr);
    if (r.status != vision::FrameStatus::kObservation) continue;
    if ((r.observation.position - frames[k].truth).norm() > 0.01) ++wrong;
    if (k > stop + 1) ++observations_after;
  }
  EXPECT_EQ(wrong, 0);
  EXPECT_EQ(observations_after, 0);
}

}  // namespace
}  // namespace topspin
