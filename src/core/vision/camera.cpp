#include "topspin/vision/camera.h"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <fstream>
#include <opencv2/calib3d.hpp>
#include <sstream>

namespace topspin {
namespace vision {
namespace {

std::vector<double> readMatrix(const YAML::Node& root, const std::string& key, int rows, int cols,
                               const std::string& source) {
  const YAML::Node n = root[key];
  if (!n) throw CalibrationError(source + ": missing key '" + key + "'");
  std::vector<double> data;
  try {
    if (n["rows"].as<int>() != rows || n["cols"].as<int>() != cols)
      throw CalibrationError(source + ": '" + key + "' must be " + std::to_string(rows) + "x" +
                             std::to_string(cols));
    data = n["data"].as<std::vector<double>>();
  } catch (const YAML::Exception&) {
    throw CalibrationError(source + ": '" + key + "' needs rows, cols and a numeric data list");
  }
  if (static_cast<int>(data.size()) != rows * cols)
    throw CalibrationError(source + ": '" + key + "' data has " + std::to_string(data.size()) +
                           " values, expected " + std::to_string(rows * cols));
  for (double v : data)
    if (!std::isfinite(v)) throw CalibrationError(source + ": '" + key + "' has a non-finite value");
  return data;
}

std::string matrixYaml(const std::string& key, int rows, int cols, const double* row_major) {
  std::ostringstream s;
  s.precision(17);
  s << key << ":\n  rows: " << rows << "\n  cols: " << cols << "\n  data: [";
  for (int i = 0; i < rows * cols; ++i) s << (i ? ", " : "") << row_major[i];
  s << "]\n";
  return s.str();
}

std::string readText(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw CalibrationError(path + ": cannot open");
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

}  // namespace

std::string validate(const CameraInfo& c) {
  if (c.width <= 0 || c.height <= 0 || c.width > 20000 || c.height > 20000)
    return "image_width/image_height must be in 1..20000 (got " + std::to_string(c.width) + "x" +
           std::to_string(c.height) + ")";
  if (c.distortion_model != "plumb_bob")
    return "distortion_model '" + c.distortion_model + "' is not supported (use plumb_bob)";
  if (c.D.size() != 5) return "distortion_coefficients must hold 5 values (k1 k2 t1 t2 k3)";
  if (!c.K.allFinite() || !c.R.allFinite() || !c.P.allFinite()) return "non-finite matrix entry";
  if (!(c.K(0, 0) > 0.0) || !(c.K(1, 1) > 0.0)) return "camera_matrix fx and fy must be > 0";
  if (c.K(1, 0) != 0.0 || c.K(2, 0) != 0.0 || c.K(2, 1) != 0.0 || c.K(2, 2) != 1.0)
    return "camera_matrix must be upper triangular with K[2][2] = 1";
  if (c.K(0, 2) < 0 || c.K(0, 2) > c.width || c.K(1, 2) < 0 || c.K(1, 2) > c.height)
    return "camera_matrix principal point lies outside the image";
  if ((c.R.transpose() * c.R - Eigen::Matrix3d::Identity()).norm() > 1e-6 ||
      c.R.determinant() < 0.0)
    return "rectification_matrix is not a rotation";
  return "";
}

CameraInfo cameraInfoFromYaml(const std::string& text, const std::string& source) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw CalibrationError(source + ": YAML syntax error at line " +
                           std::to_string(e.mark.line + 1));
  }
  if (!root.IsMap()) throw CalibrationError(source + ": not a camera_calibration YAML map");
  CameraInfo c;
  try {
    if (!root["image_width"] || !root["image_height"])
      throw CalibrationError(source + ": missing image_width or image_height");
    c.width = root["image_width"].as<int>();
    c.height = root["image_height"].as<int>();
    c.camera_name = root["camera_name"] ? root["camera_name"].as<std::string>() : "";
    c.distortion_model =
        root["distortion_model"] ? root["distortion_model"].as<std::string>() : "plumb_bob";
  } catch (const YAML::Exception&) {
    throw CalibrationError(source + ": image_width/image_height must be integers");
  }
  const auto k = readMatrix(root, "camera_matrix", 3, 3, source);
  const YAML::Node dn = root["distortion_coefficients"];
  if (!dn) throw CalibrationError(source + ": missing key 'distortion_coefficients'");
  try {
    c.D = dn["data"].as<std::vector<double>>();
  } catch (const YAML::Exception&) {
    throw CalibrationError(source + ": 'distortion_coefficients' needs a numeric data list");
  }
  for (double v : c.D)
    if (!std::isfinite(v))
      throw CalibrationError(source + ": 'distortion_coefficients' has a non-finite value");
  for (int i = 0; i < 9; ++i) c.K(i / 3, i % 3) = k[i];
  if (root["rectification_matrix"]) {
    const auto r = readMatrix(root, "rectification_matrix", 3, 3, source);
    for (int i = 0; i < 9; ++i) c.R(i / 3, i % 3) = r[i];
  }
  if (root["projection_matrix"]) {
    const auto p = readMatrix(root, "projection_matrix", 3, 4, source);
    for (int i = 0; i < 12; ++i) c.P(i / 4, i % 4) = p[i];
  } else {
    c.P.leftCols<3>() = c.K;
  }
  const std::string err = validate(c);
  if (!err.empty()) throw CalibrationError(source + ": " + err);
  return c;
}

CameraInfo loadCameraInfo(const std::string& path) { return cameraInfoFromYaml(readText(path), path); }

std::string cameraInfoToYaml(const CameraInfo& c) {
  std::ostringstream s;
  s.precision(17);
  s << "image_width: " << c.width << "\nimage_height: " << c.height
    << "\ncamera_name: " << (c.camera_name.empty() ? "camera" : c.camera_name) << "\n";
  Eigen::Matrix<double, 3, 3, Eigen::RowMajor> k = c.K, r = c.R;
  Eigen::Matrix<double, 3, 4, Eigen::RowMajor> p = c.P;
  s << matrixYaml("camera_matrix", 3, 3, k.data());
  s << "distortion_model: " << c.distortion_model << "\n";
  s << matrixYaml("distortion_coefficients", 1, static_cast<int>(c.D.size()), c.D.data());
  s << matrixYaml("rectification_matrix", 3, 3, r.data());
  s << matrixYaml("projection_matrix", 3, 4, p.data());
  return s.str();
}

Camera::Camera(std::string name, std::string frame_id, CameraInfo info,
               Eigen::Isometry3d T_table_cam)
    : name_(std::move(name)), frame_id_(std::move(frame_id)), info_(std::move(info)) {
  const std::string err = validate(info_);
  if (!err.empty()) throw CalibrationError("camera " + name_ + ": " + err);
  setPose(T_table_cam);
}

void Camera::setPose(const Eigen::Isometry3d& T_table_cam) {
  if (!T_table_cam.matrix().allFinite())
    throw CalibrationError("camera " + name_ + ": non-finite pose");
  T_table_cam_ = T_table_cam;
  T_cam_table_ = T_table_cam.inverse();
}

Eigen::Vector2d Camera::distort(const Eigen::Vector2d& xn) const {
  double xd, yd;
  distortNormalised(info_.D.data(), xn.x(), xn.y(), &xd, &yd);
  const Eigen::Matrix3d& K = info_.K;
  return Eigen::Vector2d(K(0, 0) * xd + K(0, 1) * yd + K(0, 2), K(1, 1) * yd + K(1, 2));
}

Eigen::Vector2d Camera::undistort(const Eigen::Vector2d& pixel) const {
  cv::Matx33d K;
  for (int i = 0; i < 9; ++i) K(i / 3, i % 3) = info_.K(i / 3, i % 3);
  std::vector<cv::Point2d> in{cv::Point2d(pixel.x(), pixel.y())}, out;
  cv::undistortPoints(in, out, K, info_.D, cv::noArray(), cv::noArray(),
                      cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 20, 1e-10));
  return Eigen::Vector2d(out[0].x, out[0].y);
}

bool Camera::project(const Eigen::Vector3d& p_table, Eigen::Vector2d* pixel) const {
  const Eigen::Vector3d pc = toCamera(p_table);
  if (!(pc.z() > 1e-6)) return false;
  *pixel = distort(Eigen::Vector2d(pc.x() / pc.z(), pc.y() / pc.z()));
  return true;
}

bool Camera::inImage(const Eigen::Vector2d& px, double margin) const {
  return px.x() >= -0.5 + margin && px.y() >= -0.5 + margin &&
         px.x() <= info_.width - 0.5 - margin && px.y() <= info_.height - 0.5 - margin;
}

Rig rigFromYaml(const std::string& text, const std::string& base_dir, const std::string& source) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw CalibrationError(source + ": YAML syntax error at line " +
                           std::to_string(e.mark.line + 1));
  }
  const YAML::Node cams = root["cameras"];
  if (!cams || !cams.IsSequence()) throw CalibrationError(source + ": no 'cameras' list");
  Rig rig;
  for (std::size_t i = 0; i < cams.size(); ++i) {
    const YAML::Node c = cams[i];
    // Entries without a calibration (e.g. pan-tilt bases) are tf frames only.
    if (!c["calibration"]) continue;
    const std::string where = source + ": cameras[" + std::to_string(i) + "]";
    std::string name, frame, parent, calib;
    std::vector<double> pos, q;
    try {
      frame = c["frame"].as<std::string>();
      parent = c["parent"].as<std::string>();
      calib = c["calibration"].as<std::string>();
      pos = c["translation"].as<std::vector<double>>();
      q = c["rotation"].as<std::vector<double>>();
      name = c["name"] ? c["name"].as<std::string>() : "";
    } catch (const YAML::Exception&) {
      throw CalibrationError(where + " needs frame, parent, calibration, translation [x, y, z] "
                             "and rotation [qx, qy, qz, qw]");
    }
    if (name.empty()) {
      const std::string suffix = "_optical";
      name = frame.size() > suffix.size() &&
                     frame.compare(frame.size() - suffix.size(), suffix.size(), suffix) == 0
                 ? frame.substr(0, frame.size() - suffix.size())
                 : frame;
    }
    if (parent != "table")
      throw CalibrationError(where + ": a position camera's parent must be 'table' (got '" +
                             parent + "')");
    if (pos.size() != 3 || q.size() != 4)
      throw CalibrationError(where + ": translation needs 3 values and rotation 4");
    const Eigen::Quaterniond quat(q[3], q[0], q[1], q[2]);
    if (!std::isfinite(quat.norm()) || std::abs(quat.norm() - 1.0) > 1e-3)
      throw CalibrationError(where + ": rotation is not a unit quaternion");
    for (double v : pos)
      if (!std::isfinite(v)) throw CalibrationError(where + ": translation is not finite");
    for (const Camera& other : rig.cameras)
      if (other.name() == name) throw CalibrationError(where + ": duplicate camera name " + name);
    const std::string path =
        (!calib.empty() && calib[0] == '/') || base_dir.empty() ? calib : base_dir + "/" + calib;
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() = quat.normalized().toRotationMatrix();
    T.translation() = Eigen::Vector3d(pos[0], pos[1], pos[2]);
    rig.cameras.emplace_back(name, frame, loadCameraInfo(path), T);
  }
  if (rig.cameras.size() < 2)
    throw CalibrationError(source + ": need at least two cameras with a calibration, got " +
                           std::to_string(rig.cameras.size()));
  return rig;
}

Rig loadRig(const std::string& path) {
  const std::size_t slash = path.find_last_of('/');
  return rigFromYaml(readText(path), slash == std::string::npos ? "." : path.substr(0, slash),
                     path);
}

}  // namespace vision
}  // namespace topspin
