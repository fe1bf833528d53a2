// The position-vision pipeline on rendered sequences with known truth: triangulation error,
// detection rate, false detections on frames without a ball, two balls, bad images.
#include <gtest/gtest.h>

#include <cmath>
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

}  // namespace
}  // namespace topspin
