/// @file Where the pan-tilt heads stand: each head's base pose in the table frame (position and
/// the yaw of its zero-pan direction), 001's layout as the default (one head on each side of
/// the table), and the one validation every reader of a layout uses (finite, outside the
/// table volume, unique names).
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "topspin/physics/table.h"
#include "topspin/pantilt/pan_tilt.h"

namespace topspin {
namespace pantilt {

/// One head's base: table frame, z up; zero pan looks along the base's x axis, yawed by `yaw`
/// about the table's z.
struct PanTiltBase {
  std::string name;                                   ///< the head's namespace, e.g. pantilt_left
  Eigen::Vector3d position = Eigen::Vector3d::Zero(); ///< pan/tilt axes' crossing [m]
  double yaw = 0.0;                                   ///< zero-pan direction about z [rad]
  /// T_table_base.
  Eigen::Isometry3d pose() const;
  PanTiltKinematics kinematics() const { return PanTiltKinematics(pose()); }
};

/// Height above the table surface up to which a head over the table's footprint counts as
/// inside the table volume (the ball flies there) [m].
constexpr double kHeadClearanceAboveTable = 0.5;

/// 001's layout: one head on each side of the table, diagonally (the lines of sight avoid the
/// common topspin y and sidespin z axes), 2.2 m to the side of the centre line and 1.0 m above
/// the surface, facing the table centre. A 10 m/s ball asks at most about 3.6 (left) and 5.5
/// (right) rad/s of a head there, under half of PanTiltLimits::velocity_max
/// (test_pan_tilt_layout measures it on simulated shots).
std::vector<PanTiltBase> defaultPanTiltLayout();

/// "" when the layout is usable, else one sentence naming the head and the problem: no head,
/// an empty or duplicate name, a non-finite position or yaw, a base inside the table volume
/// (over its footprint, from the floor to kHeadClearanceAboveTable above the surface).
std::string validateLayout(const std::vector<PanTiltBase>& heads,
                           const physics::TableGeometry& table = physics::TableGeometry());

}  // namespace pantilt
}  // namespace topspin
