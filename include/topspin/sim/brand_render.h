/// @file The long-lens view of a spinning ball: a white sphere with a dark printed brand patch
/// that turns with the true spin, under uneven light (Lambert shading with a self-shadowed side,
/// a specular reflection, light intensity that changes along the table) on a graded dark
/// background, with motion blur over the exposure and sensor noise (001 section III.B).
#pragma once

#include <random>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include "topspin/vision/long_lens.h"

namespace topspin {
namespace sim {

/// The printed brand: a disc on the sphere.
struct BrandPatch {
  Eigen::Vector3d dir_body = Eigen::Vector3d::UnitX();  ///< centre direction, ball body frame
  double angular_radius = 0.35;  ///< half-angle of the disc seen from the ball centre [rad]
  double albedo = 0.25;          ///< reflectance of the ink (ball = 1) [-]
  bool printed = true;           ///< false: a plain ball (no brand at all)
};

/// Uneven illumination of the scene.
struct Lighting {
  Eigen::Vector3d light_dir = Eigen::Vector3d(0.3, 0.5, 1.0);  ///< toward the lamp, table frame
  double ambient = 0.35;         ///< ambient share [-]
  double diffuse = 0.65;         ///< Lambert share [-]
  double specular = 0.5;         ///< specular reflection strength [-]
  double shininess = 30.0;       ///< Phong exponent [-]
  double gain = 230.0;           ///< grey level of a fully lit white surface [0..255]
  double gain_gradient = 0.15;   ///< relative change of the gain per metre along table x [1/m]
  double background = 35.0;      ///< background grey level [0..255]
  double background_gradient = 20.0;  ///< background change across the image [grey levels]
};

struct BrandRenderConfig {
  vision::LongLensIntrinsics camera;
  BrandPatch brand;
  Lighting light;
  double radius = 0.020;        ///< ball radius [m]
  double exposure = 0.3e-3;     ///< shutter time [s] (motion blur over it)
  int blur_samples = 3;         ///< time samples over the exposure
  int supersample = 2;          ///< sub-pixels per side (anti-aliased edges)
  double noise_sigma = 2.0;     ///< Gaussian sensor noise [grey levels]
};

/// The ball's true state during one exposure (centred on the frame time).
struct BallPose {
  Eigen::Vector3d p = Eigen::Vector3d::Zero();  ///< centre, table frame [m]
  Eigen::Vector3d v = Eigen::Vector3d::Zero();  ///< velocity, table frame [m/s]
  Eigen::Quaterniond q_table_body = Eigen::Quaterniond::Identity();  ///< orientation
  Eigen::Vector3d w = Eigen::Vector3d::Zero();  ///< spin, table frame [rad/s]
};

/// Renders the 8-bit grey image of the camera at pose T_table_cam (optical frame).
/// Deterministic in `rng` (noise only); rng may be null for a noise-free image.
cv::Mat renderBrandView(const BrandRenderConfig& config, const Eigen::Isometry3d& T_table_cam,
                        const BallPose& ball, std::mt19937_64* rng);

/// Orientation after spinning at constant ω [rad/s] for dt [s] from q.
Eigen::Quaterniond spinOrientation(const Eigen::Quaterniond& q, const Eigen::Vector3d& w,
                                   double dt);

}  // namespace sim
}  // namespace topspin
