// The brand near the limb (issue 7): a brand whose disc the search disc cuts is located by a fit
// of its visible rim to the printed disc's known size (brand_recognition.h), with a confidence
// that follows its distance from the ball centre (001: sqrt(1 - (d/R)^2) = cos of the view
// angle); the area-weighted centre of the cut blob is biased toward the ball centre. Reading
// these brands must not make the spin confidently wrong: seeded random rendered shots (spins
// 60-600 rad/s about random axes, staggered heads, no trajectory prior) give no valid spin
// more than 20 % / 20 deg off at any k <= 10.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>

#include "topspin/physics/propagator.h"
#include "topspin/sim/brand_render.h"
#include "topspin/sim/brand_scene.h"
#include "topspin/sim/scene.h"
#include "topspin/vision/brand_pose.h"
#include "topspin/vision/brand_recognition.h"
#include "topspin/pantilt/pan_tilt.h"

using namespace topspin;
using namespace topspin::vision;
using namespace topspin::pantilt;

namespace {

double median(std::vector<double> v) {
  if (v.empty()) return std::nan("");
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

struct LimbReadings {
  std::vector<double> dir_err_deg, conf_err;  // of the brands read
  int frames = 0, found = 0, rim_fits = 0;
};

/// Rendered views (random ball positions, orientations and spins) whose true brand centre lies
/// 53-66 deg from the line of sight (cos 0.4-0.6: the whole disc on the near side, cut by the
/// search disc), read by `config`.
LimbReadings readNearTheLimb(const BrandRecognitionConfig& config, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> U(-1, 1);
  const sim::BrandRenderConfig render;
  const PanTiltKinematics kin = sim::BrandSceneConfig::defaultHeads()[0];
  LimbReadings out;
  for (int tries = 0; tries < 4000 && out.frames < 60; ++tries) {
    sim::BallPose pose;
    pose.p = Eigen::Vector3d(0.6 * U(rng), 0.5 * U(rng), 0.25 + 0.1 * U(rng));
    pose.v = Eigen::Vector3d(-6 + 2 * U(rng), U(rng), U(rng));
    pose.w = Eigen::Vector3d(U(rng), U(rng), U(rng)).normalized() * (330 + 270 * U(rng));
    pose.q_table_body = Eigen::Quaterniond::UnitRandom();
    const Eigen::Isometry3d T = kin.cameraPose(kin.aim(pose.p));
    const Eigen::Vector3d ball_cam = T.inverse() * pose.p;
    const Eigen::Vector3d dir = pose.q_table_body * render.brand.dir_body;
    const BrandProjection truth = projectBrand(render.camera, T.linear(), ball_cam, dir, render.radius);
    if (truth.cos_view < 0.4 || truth.cos_view > 0.6) continue;
    ++out.frames;
    const cv::Mat img = sim::renderBrandView(render, T, pose, &rng);
    const Eigen::Vector2d bpx = render.camera.project(ball_cam);
    const double r_px = render.camera.fx * render.radius / ball_cam.z();
    BallImage ball;
    if (!locateBall(img, {bpx.x() + 1, bpx.y() - 1, r_px}, 2.5 * r_px, &ball)) continue;
    BrandRecognizer rec(config);  // a fresh background (the plain-ball shading fit)
    const BrandDetection d = rec.process(img, ball);
    if (!d.found) continue;
    ++out.found;
    out.rim_fits += d.rim_fit;
    const auto on = brandOnSphere(render.camera, ballCentreInCamera(render.camera, ball.u, ball.v,
                                                                    ball_cam.norm()),
                                  d.u, d.v, render.radius);
    if (!on) continue;
    const Eigen::Vector3d got = brandInBallFrame(T.linear(), on->p_c);
    out.dir_err_deg.push_back(std::acos(std::clamp(got.dot(dir), -1.0, 1.0)) * 180 / M_PI);
    out.conf_err.push_back(std::abs(d.confidence - truth.cos_view));
  }
  return out;
}

}  // namespace

TEST(BrandLimb, RimFitLocatesBrandsCutByTheLimb) {
  const BrandRecognitionConfig rim;  // default: rim fit with the printed disc's size
  BrandRecognitionConfig area = rim;
  area.brand_angular_radius = 0.0;  // the cut blob's area-weighted centre
  const LimbReadings a = readNearTheLimb(rim, 31), b = readNearTheLimb(area, 31);
  ASSERT_GE(a.frames, 40);
  std::printf("near the limb (cos view 0.4-0.6), %d views: rim fit read %d (%d rim fits), "
              "direction error median %.2f deg, |confidence - cos view| median %.3f; area-weighted "
              "centre read %d, median %.2f deg\n", a.frames, a.found, a.rim_fits,
              median(a.dir_err_deg), median(a.conf_err), b.found, median(b.dir_err_deg));
  EXPECT_GE(a.found, a.frames * 3 / 4) << "brands near the limb are not read";
  EXPECT_GT(a.rim_fits, a.found / 2) << "the blobs there should be cut by the search disc";
  EXPECT_LT(median(a.dir_err_deg), 3.5);
  EXPECT_LT(median(a.dir_err_deg), 0.8 * median(b.dir_err_deg)) << "the rim fit gains nothing";
  // The confidence says how far from the centre the brand is (001): cos of the view angle.
  EXPECT_LT(median(a.conf_err), 0.05);
}

TEST(BrandLimb, RandomRenderedShotsAreNeverConfidentlyWrong) {
  const physics::Model model = physics::preset("topspin");
  const physics::Propagator prop(model);
  sim::ShotConfig sc;
  sc.shots = 40;
  sc.seed = 77;
  sc.spin_min = 60;
  sc.spin_max = 600;
  sc.spin_axes = "any";
  sc.speed_min = 4;
  sc.speed_max = 12;
  sc.serve_fraction = 0.0;
  const std::vector<physics::BallState> starts = sim::generateShots(sc, model);
  const sim::BrandSceneConfig cfg;  // staggered heads, rim fit, confidence floor 0.4
  std::mt19937_64 rng(78);
  int valid10 = 0, wrong = 0, limb_readings = 0, readings = 0;
  std::vector<double> rate10, axis10;
  for (const physics::BallState& s0 : starts) {
    std::vector<double> ts;
    for (int k = 0; k < 10; ++k) ts.push_back(s0.t + k / cfg.rate_hz);
    const std::vector<physics::BallState> truth = prop.statesAt(s0, ts);
    const auto frames = sim::filmBrandSpin(cfg, truth, Eigen::Quaterniond::UnitRandom(),
                                           std::nullopt, rng);
    for (size_t k = 2; k < frames.size(); ++k) {
      for (const BrandSample& smp : frames[k].samples) limb_readings += smp.confidence < 0.55;
      readings += static_cast<int>(frames[k].samples.size());
      const BrandSpinEstimate& e = frames[k].estimate;  // no prior
      if (!e.valid) continue;
      const double re = sim::rateErrorPct(e.w, truth[k].w), ae = sim::axisErrorDeg(e.w, truth[k].w);
      if (re > 20 || ae > 20) {
        ++wrong;
        ADD_FAILURE() << "confidently wrong at k = " << k + 1 << ": " << e.w.transpose()
                      << " vs " << truth[k].w.transpose();
      }
      if (k == 9) ++valid10, rate10.push_back(re), axis10.push_back(ae);
    }
  }
  std::printf("40 rendered shots, no prior: valid at k = 10 %d, rate / axis error median %.2f %% "
              "/ %.2f deg; %d of %d readings below the former floor 0.55\n", valid10,
              median(rate10), median(axis10), limb_readings, readings);
  EXPECT_EQ(wrong, 0);
  EXPECT_GT(limb_readings, 0) << "no reading near the limb: the test shows nothing";
  EXPECT_GE(valid10, 16) << "valid share at k = 10 below 40 %";
  EXPECT_LT(median(rate10), 3.0);
  EXPECT_LT(median(axis10), 5.0);
}
