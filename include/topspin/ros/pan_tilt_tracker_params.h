/// @file Parameters of topspin/PanTiltTracker (config/pan_tilt_tracker.yaml): the member
/// initialisers are the defaults (the one place they live), declare() binds them with ranges.
/// The tracking policy and law are pantilt::TrackerConfig itself (its defaults, no copy). The
/// head's own limits and base pose are not here: they come from the heads' description
/// (bridge::readHeadConfigs under ~heads_ns), the one the simulated heads read.
#pragma once

#include <string>

#include "topspin/ros/param_set.h"
#include "topspin/pantilt/tracker.h"

namespace topspin {
namespace bridge {

struct PanTiltTrackerParams {
  std::string head = "pantilt_left";  ///< the head's namespace: <head>/joint_states, /command, ...
  std::string frame = "table";        ///< frame of the prediction and of the heads' base poses
  std::string model = "topspin";      ///< flight model that extends the prediction: preset or YAML
  std::string setup = "ittf";         ///< the lab's table and net: ittf | no_net | YAML file
  double rate_hz = 120.0;             ///< camera and control rate (a command holds 1/rate) [Hz]
  /// Parameter namespace of the heads' description (config/pan_tilt_heads.yaml: names, base
  /// poses, limits), relative to the nodelet's namespace; the same one BallSimulator's heads read.
  std::string heads_ns = "pantilt";
  /// The tracking policy and law, defaults pantilt::TrackerConfig's and PanTiltServoConfig's
  /// (lambda, pointing_gain, lost_after, image_rate_gain, preview_periods, prediction_timeout,
  /// max_velocity_sigma, max_prediction_px, home_after, search_px, ball_radius, home_x/y/z);
  /// tracker.servo.period is set from rate_hz by trackerConfig().
  pantilt::TrackerConfig tracker;
  double max_error_px = 10.0;         ///< diagnostics warn above this tracking error [px]
  io::StampGateConfig stamps;         ///< stamp gate of the live inputs (io::StampGate)
};
void declare(PanTiltTrackerParams* p, ParamSet* set);
/// The tracker's configuration: p.tracker with the control period 1 / rate_hz.
pantilt::TrackerConfig trackerConfig(const PanTiltTrackerParams& p);

}  // namespace bridge
}  // namespace topspin
