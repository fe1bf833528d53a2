/// @file The `--frame-offset DX,DY,DZ[,YAW]` flag of `predict` and `tune`: a recording's frame
/// to the `table` frame, p_table = Rz(YAW) p + d.
#pragma once

#include <string>

#include <Eigen/Geometry>

namespace topspin {
namespace cli {

struct FrameTransform {
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();  ///< rotation about z by YAW
  Eigen::Vector3d d = Eigen::Vector3d::Zero();      ///< offset [m]
  Eigen::Vector3d toTable(const Eigen::Vector3d& p) const { return R * p + d; }
  Eigen::Vector3d fromTable(const Eigen::Vector3d& p) const { return R.transpose() * (p - d); }
};

/// Parses "DX,DY,DZ[,YAW_DEG]" (empty: identity); throws UsageError naming the flag.
FrameTransform parseFrame(const std::string& s);

}  // namespace cli
}  // namespace topspin
