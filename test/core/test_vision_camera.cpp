// Camera calibration: camera_calibration YAML round trip and validation, plumb_bob projection
// and its inverse, the default rig file.
#include <gtest/gtest.h>

#include <random>

#include "topspin/vision/camera.h"
#include "vision_fixture.h"

namespace topspin {
namespace {

using vision::CalibrationError;

std::string leftYaml() {
  return vision::cameraInfoToYaml(
      vision::loadCameraInfo(std::string(TOPSPIN_SOURCE_DIR) + "/config/camera_left.yaml"));
}

TEST(VisionCamera, CalibrationYamlRoundTrip) {
  const vision::CameraInfo a =
      vision::loadCameraInfo(std::string(TOPSPIN_SOURCE_DIR) + "/config/camera_left.yaml");
  EXPECT_EQ(a.width, 640);
  EXPECT_EQ(a.height, 480);
  EXPECT_DOUBLE_EQ(a.K(0, 0), 400.0);
  EXPECT_DOUBLE_EQ(a.D[0], -0.08);
  const vision::CameraInfo b = vision::cameraInfoFromYaml(vision::cameraInfoToYaml(a));
  EXPECT_EQ(b.width, a.width);
  EXPECT_TRUE(b.K.isApprox(a.K));
  EXPECT_TRUE(b.P.isApprox(a.P));
  EXPECT_EQ(b.D, a.D);
  EXPECT_EQ(b.camera_name, "stereo_left");
}

void expectError(const std::string& text, const std::string& needle) {
  try {
    vision::cameraInfoFromYaml(text, "cam.yaml");
    ADD_FAILURE() << "accepted a calibration that should fail with '" << needle << "'";
  } catch (const CalibrationError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(needle), std::string::npos) << what;
    EXPECT_EQ(what.find('\n'), std::string::npos) << "one line: " << what;
  }
}

std::string replace(std::string s, const std::string& from, const std::string& to) {
  const std::size_t at = s.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  return at == std::string::npos ? s : s.replace(at, from.size(), to);
}

TEST(VisionCamera, BadCalibrationsNameTheField) {
  const std::string good = leftYaml();
  expectError("image_width: [", "syntax");
  expectError(replace(good, "image_width: 640", "image_width: -5"), "image_width");
  expectError(replace(good, "camera_matrix", "camera_matrx"), "camera_matrix");
  expectError(replace(good, "data: [400", "data: [-400"), "fx");
  expectError(replace(good, "distortion_model: plumb_bob", "distortion_model: equidistant"),
              "distortion_model");
  expectError(replace(good, "rows: 3\n  cols: 4", "rows: 2\n  cols: 4"), "projection_matrix");
  expectError(replace(good, "data: [400", "data: [.nan"), "camera_matrix");
  // Principal point outside the image.
  expectError(replace(good, "321.5", "900"), "principal point");
}

TEST(VisionCamera, ProjectAndUndistortAreInverse) {
  const vision::Rig rig = test::defaultRig();
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (const auto& cam : rig.cameras) {
    int tried = 0;
    for (int k = 0; k < 200; ++k) {
      const Eigen::Vector3d p(1.5 * u(rng), 0.8 * u(rng), 0.3 + 0.3 * u(rng));
      Eigen::Vector2d px;
      ASSERT_TRUE(cam.project(p, &px));
      if (!cam.inImage(px)) continue;
      ++tried;
      const Eigen::Vector2d xn = cam.undistort(px);
      const Eigen::Vector3d pc = cam.toCamera(p);
      EXPECT_NEAR(xn.x(), pc.x() / pc.z(), 1e-7);
      EXPECT_NEAR(xn.y(), pc.y() / pc.z(), 1e-7);
      EXPECT_LT((cam.distort(xn) - px).norm(), 1e-5);
    }
    EXPECT_GT(tried, 150) << cam.name() << ": most of the flight volume must be in view";
  }
}

TEST(VisionCamera, DefaultRigSeesTheWholeTable) {
  const vision::Rig rig = test::defaultRig();
  ASSERT_EQ(rig.cameras.size(), 2u);  // the pan-tilt bases have no calibration
  EXPECT_EQ(rig.cameras[0].name(), "stereo_left");
  EXPECT_EQ(rig.cameras[0].frameId(), "stereo_left_optical");
  for (const auto& cam : rig.cameras)
    for (double x : {-1.37, 1.37})
      for (double y : {-0.7625, 0.7625})
        for (double z : {0.0, 0.5}) {
          Eigen::Vector2d px;
          ASSERT_TRUE(cam.project(Eigen::Vector3d(x, y, z), &px));
          EXPECT_TRUE(cam.inImage(px, 5.0))
              << cam.name() << " misses (" << x << ", " << y << ", " << z << ") at " << px.transpose();
        }
  // REP-103: the optical z axis points at the table, y (image down) points down in the world.
  for (const auto& cam : rig.cameras) {
    const Eigen::Matrix3d R = cam.poseInTable().linear();
    EXPECT_LT(R.col(2).z(), -0.3);
    EXPECT_LT(R.col(1).z(), 0.0);
  }
}

TEST(VisionCamera, BadRigsNameTheProblem) {
  const std::string dir = std::string(TOPSPIN_SOURCE_DIR) + "/config";
  auto expectRigError = [&](const std::string& text, const std::string& needle) {
    try {
      vision::rigFromYaml(text, dir, "rig.yaml");
      ADD_FAILURE() << "accepted a rig that should fail with '" << needle << "'";
    } catch (const CalibrationError& e) {
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    }
  };
  const std::string one =
      "cameras:\n  - {frame: a_optical, parent: table, calibration: camera_left.yaml, "
      "translation: [0, 2, 2], rotation: [0, 0, 0, 1]}\n";
  expectRigError(one, "at least two");
  expectRigError(one + "  - {frame: b_optical, parent: table, calibration: camera_right.yaml, "
                       "translation: [0, 2, 2], rotation: [0, 0, 0, 2]}\n",
                 "unit quaternion");
  expectRigError(one + "  - {frame: b_optical, parent: world, calibration: camera_right.yaml, "
                       "translation: [0, 2, 2], rotation: [0, 0, 0, 1]}\n",
                 "parent");
  expectRigError(one + "  - {frame: b_optical, parent: table, calibration: missing.yaml, "
                       "translation: [0, 2, 2], rotation: [0, 0, 0, 1]}\n",
                 "cannot open");
  expectRigError(one + "  - {frame: a_optical, parent: table, calibration: camera_right.yaml, "
                       "translation: [0, 2, 2], rotation: [0, 0, 0, 1]}\n",
                 "duplicate");
  expectRigError("cameras: 3\n", "cameras");
}

}  // namespace
}  // namespace topspin
