/// @file Calibrated pinhole camera with plumb_bob distortion (the content of a
/// sensor_msgs/CameraInfo and of a camera_calibration YAML file) and its pose in `table`.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <stdexcept>
#include <string>
#include <vector>

namespace topspin {
namespace vision {

/// Bad calibration or rig file / data; what() names the field (and the file).
class CalibrationError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Intrinsic calibration, field for field a sensor_msgs/CameraInfo (distortion "plumb_bob":
/// D = [k1, k2, t1, t2, k3]).
struct CameraInfo {
  std::string camera_name;
  int width = 0;                                           ///< image width [px]
  int height = 0;                                          ///< image height [px]
  Eigen::Matrix3d K = Eigen::Matrix3d::Identity();         ///< intrinsic matrix [px]
  std::string distortion_model = "plumb_bob";
  std::vector<double> D = std::vector<double>(5, 0.0);     ///< k1, k2, t1, t2, k3 [-]
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();         ///< rectification rotation [-]
  Eigen::Matrix<double, 3, 4> P = Eigen::Matrix<double, 3, 4>::Zero();  ///< projection [px]
};

/// "" when the calibration is usable, else a sentence naming the bad field.
std::string validate(const CameraInfo& info);
/// Parses camera_calibration YAML text; `source` names it in errors. Throws CalibrationError.
CameraInfo cameraInfoFromYaml(const std::string& text, const std::string& source = "<yaml>");
/// Reads a camera_calibration YAML file. Throws CalibrationError.
CameraInfo loadCameraInfo(const std::string& path);
/// camera_calibration YAML text that cameraInfoFromYaml reads back to the same calibration.
std::string cameraInfoToYaml(const CameraInfo& info);

/// A calibrated camera placed in the `table` frame. The optical frame follows REP-103
/// (z forward, x right, y down).
class Camera {
 public:
  Camera() = default;
  /// @param T_table_cam pose of the optical frame in `table` (maps camera points to table).
  Camera(std::string name, std::string frame_id, CameraInfo info, Eigen::Isometry3d T_table_cam);

  const std::string& name() const { return name_; }
  const std::string& frameId() const { return frame_id_; }
  const CameraInfo& info() const { return info_; }
  int width() const { return info_.width; }
  int height() const { return info_.height; }
  const Eigen::Isometry3d& poseInTable() const { return T_table_cam_; }
  /// Optical centre in `table` [m].
  Eigen::Vector3d centre() const { return T_table_cam_.translation(); }
  /// Replaces the pose (e.g. from tf2).
  void setPose(const Eigen::Isometry3d& T_table_cam);

  /// Table point -> camera optical frame [m].
  Eigen::Vector3d toCamera(const Eigen::Vector3d& p_table) const { return T_cam_table_ * p_table; }
  /// Normalised (undistorted) image coordinates -> distorted pixel (plumb_bob) [px].
  Eigen::Vector2d distort(const Eigen::Vector2d& xn) const;
  /// Distorted pixel -> normalised undistorted coordinates (iterative inverse, cv::undistortPoints).
  Eigen::Vector2d undistort(const Eigen::Vector2d& pixel) const;
  /// Projects a table point to a distorted pixel; false when it lies behind the camera.
  bool project(const Eigen::Vector3d& p_table, Eigen::Vector2d* pixel) const;
  /// True when the pixel lies inside the image.
  bool inImage(const Eigen::Vector2d& pixel, double margin = 0.0) const;

 private:
  std::string name_, frame_id_;
  CameraInfo info_;
  Eigen::Isometry3d T_table_cam_ = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d T_cam_table_ = Eigen::Isometry3d::Identity();
};

/// plumb_bob distortion of normalised coordinates, templated for Ceres autodiff.
/// @param d k1, k2, t1, t2, k3
template <typename T>
void distortNormalised(const double* d, const T& x, const T& y, T* xd, T* yd) {
  const T r2 = x * x + y * y;
  const T radial = T(1.0) + d[0] * r2 + d[1] * r2 * r2 + d[4] * r2 * r2 * r2;
  *xd = x * radial + T(2.0 * d[2]) * x * y + d[3] * (r2 + T(2.0) * x * x);
  *yd = y * radial + d[2] * (r2 + T(2.0) * y * y) + T(2.0 * d[3]) * x * y;
}

/// The cameras watching the table, as described by config/cameras.yaml.
struct Rig {
  std::vector<Camera> cameras;
};

/// Parses a rig YAML (config/cameras.yaml: the tf layout `frame`, `parent`, `translation`,
/// `rotation` of the ROS layer plus `calibration` and optional `name`); entries without a
/// calibration are skipped. Calibration paths are relative to `base_dir`.
Rig rigFromYaml(const std::string& text, const std::string& base_dir,
                const std::string& source = "<yaml>");
/// Reads a rig file (calibration files relative to its directory). Throws CalibrationError.
Rig loadRig(const std::string& path);

}  // namespace vision
}  // namespace topspin
