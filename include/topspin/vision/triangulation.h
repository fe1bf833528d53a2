/// @file N-view triangulation of the ball centre: linear DLT on undistorted rays, then
/// non-linear refinement of the pixel reprojection error through the full distortion model
/// (Ceres), covariance from pixel noise and geometry, and reprojection-error gating.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "topspin/vision/camera.h"

namespace topspin {
namespace vision {

/// One camera's measurement of the ball centre.
struct View {
  const Camera* camera = nullptr;
  Eigen::Vector2d pixel = Eigen::Vector2d::Zero();  ///< distorted image point [px]
  double sigma_px = 0.3;                            ///< its standard deviation per axis [px]
};

struct TriangulationOptions {
  bool refine = true;                ///< Ceres refinement after the DLT
  double max_reprojection_px = 1.5;  ///< gate on the largest residual after refinement [px]
  bool drop_worst = true;            ///< with >= 3 views, retry without the worst view
  int max_iterations = 20;
};

struct Triangulation {
  bool ok = false;
  std::string message;                                      ///< why, when !ok
  Eigen::Vector3d position = Eigen::Vector3d::Zero();      ///< in `table` [m]
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();    ///< [m^2]
  std::vector<double> residual_px;  ///< reprojection error per used view [px]
  double rms_reprojection_px = 0.0;
  std::vector<int> used;            ///< indices of the views used
};

/// Linear triangulation (DLT, Hartley-Zisserman 12.2) of undistorted rays; needs >= 2 views.
/// Returns false for degenerate geometry (parallel rays) or a point behind a camera.
bool triangulateDlt(const std::vector<View>& views, Eigen::Vector3d* position);

/// DLT + refinement + covariance + gating. Never throws for bad geometry: ok = false.
Triangulation triangulate(const std::vector<View>& views, const TriangulationOptions& options = {});

/// Covariance of a point from its views: (J^T Sigma^-1 J)^-1, J the pixel Jacobian [m^2].
Eigen::Matrix3d triangulationCovariance(const std::vector<View>& views,
                                        const Eigen::Vector3d& position);

}  // namespace vision
}  // namespace topspin
