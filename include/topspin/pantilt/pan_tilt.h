/// @file A pan-tilt head carrying a long-lens camera: the kinematic chain table -> head (base)
/// -> pan (about the base's z) -> tilt (about the pan frame's y, positive looks down) ->
/// camera optical frame, built with ViSP's vpHomogeneousMatrix; equivalent to 001 eq (13)-(15)
/// (Rodrigues about the pan axis after the tilt rotation about the camera's x). The head obeys
/// joint limits, velocity and acceleration limits and a command latency.
#pragma once

#include <deque>
#include <string>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace topspin {
namespace pantilt {

/// Joint indices (never bare 0, 1).
enum PanTiltJoint : int { kPan = 0, kTilt = 1, kPanTiltJoints = 2 };

struct PanTiltLimits {
  double pan_min = -2.6, pan_max = 2.6;    ///< [rad]
  double tilt_min = -1.0, tilt_max = 1.2;  ///< [rad] (positive looks down)
  double velocity_max = 12.0;              ///< per joint [rad/s]
  double acceleration_max = 300.0;         ///< per joint [rad/s^2]
  double latency = 0.008;                  ///< command to motion delay [s]
  /// "" when usable, else a sentence naming the bad field.
  std::string validate() const;
};

/// The chain's geometry and the 001 eq (13)-(15) closed form.
class PanTiltKinematics {
 public:
  /// `T_table_base`: the head's base in the table frame (x forward at zero pan, z up);
  /// `camera_offset`: the optical centre in the tilt frame [m] (zero: on both axes).
  explicit PanTiltKinematics(const Eigen::Isometry3d& T_table_base,
                             const Eigen::Vector3d& camera_offset = Eigen::Vector3d::Zero());
  /// T_table_cam (optical frame) at joint angles q = (pan, tilt) [rad].
  Eigen::Isometry3d cameraPose(const Eigen::Vector2d& q) const;
  /// 001 eq (13)-(15) literally: R = (R_r(β) R_x(α))^{-1} R_0 with R_0 the optical frame's
  /// extrinsic rotation (table -> camera) at q = 0, β the pan angle about the pan axis r in
  /// initial camera coordinates, α the tilt angle about the camera x axis. Returns the
  /// extrinsic rotation table -> camera, i.e. R_table_cam^T.
  Eigen::Matrix3d extrinsicEq15(const Eigen::Vector2d& q) const;
  /// Joint angles that put the table point p on the optical axis (no limits applied).
  Eigen::Vector2d aim(const Eigen::Vector3d& p_table) const;
  /// 6x2 Jacobian: camera twist (v, ω) in the optical frame per joint rate [m/s, rad/s per rad/s].
  Eigen::Matrix<double, 6, 2> cameraJacobian(const Eigen::Vector2d& q) const;
  const Eigen::Isometry3d& base() const { return T_table_base_; }

 private:
  Eigen::Isometry3d T_table_base_;
  Eigen::Vector3d offset_;
};

/// The head's state and dynamics: velocity commands take effect `latency` after they are
/// sent, then the joints follow within the acceleration and velocity limits and stop at the
/// joint limits.
class PanTiltHead {
 public:
  PanTiltHead(const PanTiltKinematics& kinematics, const PanTiltLimits& limits,
              const Eigen::Vector2d& q0 = Eigen::Vector2d::Zero());
  /// Sends a joint velocity command [rad/s] at time t [s]; non-finite commands are refused
  /// (returns false, nothing changes).
  bool command(double t, const Eigen::Vector2d& qdot);
  /// Takes the measured joint state q [rad], qdot [rad/s] at time t [s] (a tracker's model of
  /// a real head): commands in flight that have acted by t become the target, later ones stay
  /// pending; a joint on a limit (within 1e-6 rad) reads as at the limit.
  void sync(double t, const Eigen::Vector2d& q, const Eigen::Vector2d& qdot);
  /// Advances the joints to time t [s] in steps of at most `dt` [s]. A span longer than the
  /// joints need to settle on their last command is stepped until they have, and the rest is
  /// the constant-velocity motion (stopped at a limit) those steps would give, in closed form:
  /// a stamp a day ahead costs a few thousand steps, not 8.6e7.
  void advanceTo(double t, double dt = 1e-3);
  double time() const { return t_; }
  const Eigen::Vector2d& q() const { return q_; }
  const Eigen::Vector2d& qdot() const { return qdot_; }
  /// True for a joint pressed against a limit at the last step.
  bool atLimit(int joint) const { return at_limit_[joint]; }
  /// Joint state predicted at time t >= time(), with the commands in flight.
  Eigen::Vector2d predictQ(double t) const;
  const PanTiltKinematics& kinematics() const { return kin_; }
  const PanTiltLimits& limits() const { return limits_; }
  Eigen::Isometry3d cameraPose() const { return kin_.cameraPose(q_); }

 private:
  void step(double h);
  /// The bounded stepping loop of advanceTo (issue 20 item 3).
  void stepTo(double t, double dt);
  PanTiltKinematics kin_;
  PanTiltLimits limits_;
  double t_ = 0.0;
  Eigen::Vector2d q_, qdot_ = Eigen::Vector2d::Zero(), target_ = Eigen::Vector2d::Zero();
  bool at_limit_[kPanTiltJoints] = {false, false};
  struct Pending {
    double t_apply;
    Eigen::Vector2d qdot;
  };
  std::deque<Pending> pending_;
};

}  // namespace pantilt
}  // namespace topspin
