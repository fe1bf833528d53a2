/// @file The long-lens pan-tilt camera's pinhole model (001 eq 7): intrinsics, projection and
/// back-projection in the REP-103 optical frame (z forward, x right, y down).
#pragma once

#include <string>

#include <Eigen/Core>

namespace topspin {
namespace vision {

/// Pinhole intrinsics of a long-lens camera (no distortion: images are undistorted upstream).
struct LongLensIntrinsics {
  double fx = 2400.0;  ///< focal length along u [px]
  double fy = 2400.0;  ///< focal length along v [px]
  double cx = 320.0;   ///< principal point u [px]
  double cy = 240.0;   ///< principal point v [px]
  int width = 640;     ///< image width [px]
  int height = 480;    ///< image height [px]

  /// Projects a point in the optical frame [m] to pixels [px]; requires z > 0.
  Eigen::Vector2d project(const Eigen::Vector3d& p_cam) const {
    return Eigen::Vector2d(fx * p_cam.x() / p_cam.z() + cx, fy * p_cam.y() / p_cam.z() + cy);
  }
  /// Normalised ray (x̃, ỹ, 1) through pixel (u, v): 001 eq (7) with s = 1.
  Eigen::Vector3d ray(double u, double v) const {
    return Eigen::Vector3d((u - cx) / fx, (v - cy) / fy, 1.0);
  }
  /// Image centre [px].
  Eigen::Vector2d centre() const { return Eigen::Vector2d(cx, cy); }
  /// "" when usable, else a sentence naming the bad field.
  std::string validate() const;
};

}  // namespace vision
}  // namespace topspin
