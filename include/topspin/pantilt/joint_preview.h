/// @file Preview of an acceleration-limited joint: the velocity command for the next period
/// that keeps the joint closest to a nominal path at the camera's next exposures. A pan-tilt
/// head reaches a commanded velocity at its acceleration limit; a law that asks each period for
/// the velocity of that period (the chord of the predicted aim plus the feedback) is exact
/// while the steps between periods are small, but at a bounce the line of sight turns by a few
/// rad/s within a millisecond, and a head that starts turning at the contact trails the ball by
/// up to Δω² / (2 a) (6 mrad, 15 px at 2400 px, for 2.2 rad/s and 300 rad/s²). Knowing the turn
/// from the prediction, the head can start it before the contact and share the error between
/// the exposures before and after it. The preview simulates the joint (velocity toward the
/// command at the acceleration limit, then held; velocity limit) over `nominal.size()`
/// periods, the commands of all but the last free, and minimises the squared distance to the
/// nominal path (the integral of the nominal velocities) at the exposures in those periods, by
/// coordinate descent (golden section per command over the velocities the joint can reach).
/// Where the nominal velocities are reached in time it returns (nearly) the nominal command.
#pragma once

#include <string>
#include <vector>

namespace topspin {
namespace pantilt {

struct JointPreviewConfig {
  double period = 1.0 / 120.0;     ///< a command holds this long [s]
  double acceleration_max = 300.0; ///< [rad/s^2]
  double velocity_max = 12.0;      ///< [rad/s]
  /// The camera's exposures fall at frame_offset + k period after the first period starts,
  /// in (0, period] [s].
  double frame_offset = 1.0 / 120.0;
  /// Most coordinate-descent sweeps over the free commands; they stop earlier once a sweep
  /// moves no command by more than 1e-6 rad/s. The free commands are coupled (each one's
  /// period shifts every later exposure), so three sweeps (the former default) left the plan
  /// of a bounce's turn unconverged, its largest distance at the exposures 1.2-2.8x the
  /// converged plan's (test_joint_preview) [-]
  int sweeps = 20;
  /// "" when usable, else a sentence naming the bad field.
  std::string validate() const;
};

/// The command [rad/s] for the first period. `v0`: the joint's velocity [rad/s] when the first
/// period starts; `nominal`: the velocity [rad/s] the law asks for in each of the next periods
/// (at least 2: the last one is commanded as is, the others are free). Returns nominal[0] for
/// fewer than 2 periods, non-finite input or a config that does not validate (0 for none).
double previewCommand(double v0, const std::vector<double>& nominal, const JointPreviewConfig& config);

/// The joint's position [rad, relative to its position when the first period starts] at
/// `times` [s from then] under `commands` [rad/s] (one per period) from velocity v0 [rad/s]:
/// the simulation the preview minimises over. Empty for no command, non-finite v0 or a config
/// that does not validate.
std::vector<double> previewPositions(double v0, const std::vector<double>& commands,
                                     const std::vector<double>& times, const JointPreviewConfig& config);

}  // namespace pantilt
}  // namespace topspin
