// N-view triangulation: exactness, refinement through the distortion, covariance matching the
// Monte Carlo scatter, reprojection gating and the leave-one-out retry, bad input.
#include <gtest/gtest.h>

#include <random>

#include "topspin/vision/triangulation.h"
#include "vision_fixture.h"

namespace topspin {
namespace {

using vision::View;

/// The default pair plus a third camera behind the robot's end line.
std::vector<vision::Camera> threeCameras() {
  std::vector<vision::Camera> cams = test::defaultRig().cameras;
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  // Optical z along +x tilted 25 degrees down, x toward -y, y down.
  const double tilt = 25.0 * M_PI / 180.0;
  const Eigen::Vector3d z(std::cos(tilt), 0.0, -std::sin(tilt)), x(0, -1, 0);
  T.linear().col(0) = x;
  T.linear().col(1) = z.cross(x);
  T.linear().col(2) = z;
  T.translation() = Eigen::Vector3d(-2.6, 0.0, 1.6);
  cams.emplace_back("behind", "behind_optical", cams[0].info(), T);
  return cams;
}

std::vector<View> viewsOf(const std::vector<vision::Camera>& cams, const Eigen::Vector3d& p,
                          double sigma, std::mt19937_64* rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  std::vector<View> views;
  for (const auto& c : cams) {
    View v;
    v.camera = &c;
    EXPECT_TRUE(c.project(p, &v.pixel));
    if (rng) v.pixel += sigma * Eigen::Vector2d(n(*rng), n(*rng));
    v.sigma_px = sigma;
    views.push_back(v);
  }
  return views;
}

TEST(VisionTriangulation, ExactWithTwoAndThreeViews) {
  const auto cams = threeCameras();
  std::mt19937_64 rng(2);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int k = 0; k < 50; ++k) {
    const Eigen::Vector3d p(1.3 * u(rng), 0.7 * u(rng), 0.25 + 0.2 * u(rng));
    auto views = viewsOf(cams, p, 0.3, nullptr);
    Eigen::Vector3d dlt;
    ASSERT_TRUE(vision::triangulateDlt(views, &dlt));
    EXPECT_LT((dlt - p).norm(), 1e-6);
    const auto r3 = vision::triangulate(views);
    ASSERT_TRUE(r3.ok) << r3.message;
    EXPECT_LT((r3.position - p).norm(), 1e-7);
    views.pop_back();
    const auto r2 = vision::triangulate(views);
    ASSERT_TRUE(r2.ok) << r2.message;
    EXPECT_LT((r2.position - p).norm(), 1e-7);
    EXPECT_LT(r2.rms_reprojection_px, 1e-4);
  }
}

TEST(VisionTriangulation, CovarianceMatchesScatterAndRefinementBeatsDlt) {
  const auto cams = test::defaultRig().cameras;
  std::mt19937_64 rng(77);
  std::uniform_real_distribution<double> u(-1, 1);
  // Pixel noise of a size drawn at random: the covariance must follow it.
  const double sigma = 0.2 + 1.5 * std::uniform_real_distribution<double>(0, 1)(rng);
  double nees = 0.0, err_dlt = 0.0, err_ref = 0.0;
  const int n = 600;
  for (int k = 0; k < n; ++k) {
    const Eigen::Vector3d p(1.3 * u(rng), 0.7 * u(rng), 0.25 + 0.2 * u(rng));
    const auto views = viewsOf(cams, p, sigma, &rng);
    vision::TriangulationOptions o;
    o.max_reprojection_px = 10.0 * sigma;
    const auto r = vision::triangulate(views, o);
    ASSERT_TRUE(r.ok) << r.message;
    const Eigen::Vector3d e = r.position - p;
    nees += e.dot(r.covariance.inverse() * e);
    err_ref += e.squaredNorm();
    Eigen::Vector3d dlt;
    ASSERT_TRUE(vision::triangulateDlt(views, &dlt));
    err_dlt += (dlt - p).squaredNorm();
  }
  // Mean NEES of a consistent 3-D estimate is 3; with 2 views the fit has 1 dof of residual.
  EXPECT_NEAR(nees / n, 3.0, 0.45) << "sigma " << sigma;
  EXPECT_LT(err_ref, err_dlt) << "the reprojection refinement must beat the algebraic DLT";
}

TEST(VisionTriangulation, GatesABadViewAndDropsItWithThreeViews) {
  const auto cams = threeCameras();
  std::mt19937_64 rng(9);
  const Eigen::Vector3d p(0.4, -0.2, 0.3);
  // The wrong blob in one camera, displaced by a random 8..30 px.
  const double shift = std::uniform_real_distribution<double>(8.0, 30.0)(rng);
  auto views = viewsOf(cams, p, 0.3, nullptr);
  views[1].pixel.x() += shift;
  const auto r3 = vision::triangulate(views);
  ASSERT_TRUE(r3.ok) << r3.message;
  EXPECT_EQ(r3.used, (std::vector<int>{0, 2}));
  EXPECT_LT((r3.position - p).norm(), 1e-6);
  views.pop_back();
  const auto r2 = vision::triangulate(views);
  EXPECT_FALSE(r2.ok);
  EXPECT_NE(r2.message.find("reprojection"), std::string::npos) << r2.message;
  vision::TriangulationOptions no_drop;
  no_drop.drop_worst = false;
  views = viewsOf(cams, p, 0.3, nullptr);
  views[1].pixel.x() += shift;
  EXPECT_FALSE(vision::triangulate(views, no_drop).ok);
}

TEST(VisionTriangulation, BadInputIsRefusedWithAReason) {
  const auto cams = test::defaultRig().cameras;
  const Eigen::Vector3d p(0.1, 0.1, 0.2);
  auto views = viewsOf(cams, p, 0.3, nullptr);
  EXPECT_FALSE(vision::triangulate({views[0]}).ok);
  auto bad = views;
  bad[0].pixel.x() = std::nan("");
  const auto r = vision::triangulate(bad);
  EXPECT_FALSE(r.ok);
  EXPECT_FALSE(r.message.empty());
  bad = views;
  bad[1].sigma_px = 0.0;
  EXPECT_FALSE(vision::triangulate(bad).ok);
  bad = views;
  bad[1].camera = nullptr;
  EXPECT_FALSE(vision::triangulate(bad).ok);
  // The same camera twice: parallel rays, no depth.
  bad = {views[0], views[0]};
  const auto same = vision::triangulate(bad);
  EXPECT_FALSE(same.ok);
  EXPECT_NE(same.message.find("degenerate"), std::string::npos) << same.message;
}

}  // namespace
}  // namespace topspin
