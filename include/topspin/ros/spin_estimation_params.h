/// @file Parameters of topspin/SpinEstimation (config/spin_estimation.yaml): the member
/// initialisers are the defaults (the one place they live), declare() binds them with ranges.
#pragma once

#include <string>

#include "topspin/ros/param_set.h"

namespace topspin {
namespace bridge {

struct SpinEstimationParams {
  std::string cameras = "pantilt_left,pantilt_right";  ///< pan-tilt camera namespaces, comma-separated
  std::string frame = "table";        ///< frame of the ball state and of the published spin
  double frame_tolerance = 0.002;     ///< images this close in time are one frame [s]
  double state_timeout = 0.1;         ///< a ball state older than this is not used [s]
  double prior_timeout = 0.5;         ///< a trajectory spin older than this is not used [s]
  double ball_radius = 0.02;          ///< r [m]
  double threshold = 12.0;            ///< smallest T_r of 001 eq (5) [grey levels]
  double relative_threshold = 0.3;    ///< T_r(x, y) share of the background [-]
  double alpha = 0.5;                 ///< background update rate of 001 eq (6) [-]
  double min_confidence = 0.4;        ///< brand readings below this are dropped [-]
  int min_frames = 3;                 ///< brand frames before a spin [-]
  /// Half-angle of the ball's printed brand disc seen from its centre [rad]: brands cut by
  /// the limb are located by a fit of their rim to this size (0: not used).
  double brand_angular_radius = 0.35;
  double max_rate = 700.0;            ///< largest spin rate searched [rad/s]
  /// Take the trajectory prior from the ball state's spin (a filter with spin as state) as
  /// well as from `spin_prior`.
  bool prior_from_state = false;
  /// The lab's table (preset or YAML, contracts.md section 12): its surface height tells when
  /// the ball bounced between its state and an image (the brand track restarts there).
  std::string setup = "ittf";
  /// Images per camera held for their camera's tf (tf2_ros::MessageFilter queue); the oldest is
  /// dropped, seen without a brand, when more wait [-]
  int tf_queue = 3;
  io::StampGateConfig stamps;         ///< stamp gate of the live inputs (io::StampGate)
};
void declare(SpinEstimationParams* p, ParamSet* set);

}  // namespace bridge
}  // namespace topspin
