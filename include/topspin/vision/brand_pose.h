/// @file The ball's 3D pose from one long-lens image (001 section III.C-D): ball centre in the
/// camera frame from its pixel and the distance given by the position vision system (eq 7-9),
/// the brand's centre on the sphere (eq 10-11), the pose vector in camera coordinates (eq 12)
/// and in ball coordinates, whose axes are the `table` axes (eq 16).
#pragma once

#include <optional>

#include <Eigen/Core>

#include "topspin/vision/long_lens.h"

namespace topspin {
namespace vision {

/// 001 eq (7)-(9): ball centre (X_b, Y_b, Z_b) in the optical frame [m] from its pixel
/// (u_b, v_b) [px] and its distance D = ||P_b - P_c|| from the camera centre [m] (eq 8).
Eigen::Vector3d ballCentreInCamera(const LongLensIntrinsics& cam, double u_b, double v_b,
                                   double distance);

/// Result of intersecting the brand pixel's ray with the ball (001 eq 10-11).
struct BrandOnSphere {
  Eigen::Vector3d p_c;  ///< P_c = brand centre minus ball centre, optical frame [m] (eq 12)
  bool grazing = false; ///< the ray missed the sphere (noise at the limb): tangent point used
};

/// 001 eq (10)-(12): brand centre on the sphere of radius r [m] centred at `ball_cam` (optical
/// frame [m]) seen at pixel (u_m, v_m) [px]; the smaller root s of a s^2 + b s + c = 0 (the
/// near side). Returns nullopt for non-finite input or a ball behind the camera.
std::optional<BrandOnSphere> brandOnSphere(const LongLensIntrinsics& cam,
                                           const Eigen::Vector3d& ball_cam, double u_m,
                                           double v_m, double radius);

/// 001 eq (16): P_b = R^{-1} P_c with R the rotation of table -> optical frame, i.e.
/// P_b = R_table_cam P_c; returned as a unit vector (the brand direction in ball coordinates).
Eigen::Vector3d brandInBallFrame(const Eigen::Matrix3d& R_table_cam, const Eigen::Vector3d& p_c);

/// Inverse of the above for a known pose: the pixel [px] of the brand centre at unit direction
/// `dir_table` on a ball at `ball_cam`, and whether it faces the camera.
struct BrandProjection {
  Eigen::Vector2d pixel;
  bool visible = false;       ///< on the hemisphere facing the camera
  double cos_view = 0.0;      ///< cosine between the surface normal and the line of sight
};
BrandProjection projectBrand(const LongLensIntrinsics& cam, const Eigen::Matrix3d& R_table_cam,
                             const Eigen::Vector3d& ball_cam, const Eigen::Vector3d& dir_table,
                             double radius);

}  // namespace vision
}  // namespace topspin
