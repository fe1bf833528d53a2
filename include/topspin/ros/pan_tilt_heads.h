/// @file The ROS side of the simulated pan-tilt heads (sim::PanTiltRig) inside topspin/BallSimulator:
/// per head `<name>/joint_states` (sensor_msgs/JointState, pan and tilt), commands in on
/// `<name>/command` (sensor_msgs/JointState, `velocity` = (pan, tilt) [rad/s], validated: wrong
/// size, non-finite or stale commands get a throttled warning and are ignored), the dynamic tf2
/// chain `table` -> `<name>_base` -> `<name>_pan` -> `<name>_tilt` -> `<name>_optical`, and the
/// long-lens view (`<name>/image_raw` mono8 + `<name>/camera_info`, stamped at the middle of the
/// exposure) rendered with the true ball orientation when the ball is in the camera's view.
/// The heads themselves (names, base poses, limits) come from the shared `pantilt` namespace
/// (config/pan_tilt_heads.yaml, bridge::readHeadConfigs, the same reader as the trackers'); the
/// simulation keys (PanTiltHeadsParams) from there too, `~pantilt/` overriding them.
/// Heads can be triggered at different phases of the frame (`trigger_offsets`, default head 1
/// half a frame after head 0): each head's messages carry its own exposure time.
#pragma once

#include <condition_variable>
#include <cstdint>
#include <memory>
#include <mutex>
#include <random>
#include <string>
#include <vector>

#include <geometry_msgs/TransformStamped.h>
#include <image_transport/image_transport.h>
#include <ros/ros.h>
#include <sensor_msgs/JointState.h>
#include <tf2_ros/transform_broadcaster.h>

#include "topspin/physics/types.h"
#include "topspin/ros/pan_tilt_head_config.h"
#include "topspin/ros/param_set.h"
#include "topspin/sim/pan_tilt_rig.h"

namespace topspin {
namespace bridge {

/// Simulation parameters of the heads (config/pan_tilt_heads.yaml, besides the heads' own
/// description in PanTiltHeadConfig); the member initialisers are the defaults and equal the
/// core's (a test checks both).
struct PanTiltHeadsParams {
  int every = 1;                 ///< render the long-lens views every N-th simulator frame [-]
  /// The rig: sim::PanTiltRigConfig itself, read straight into (command_timeout, and of the
  /// render exposure, noise_sigma; the rest at the core's values), its defaults the core's;
  /// the heads, their limits and the trigger lists are set by toRigConfig().
  sim::PanTiltRigConfig rig;
  double wait_commands = 0.05;   ///< image mode: longest wall wait for the trackers' commands [s]
  double occlusion_prob = 0.0;   ///< probability a head's view of the ball is blocked (no image) [-]
  /// Per head, comma-separated: hardware-trigger phase as a share of the frame period, in
  /// [0, 1) [-] (sim::PanTiltRigConfig::trigger_offset). A staggered head's tf, joint state and
  /// image are stamped at its own exposure, between the previous frame and this one (published
  /// at this frame's clock: never stamped in the future).
  std::string trigger_offsets = "0.0,0.5";
  /// Comma-separated: every head's frame i is exposed entry i mod size earlier, as a share of
  /// the frame period [-] (sim::PanTiltRigConfig::trigger_jitter; "0.0": uniform frames).
  std::string trigger_jitter = "0.0,0.1";
};
void declare(PanTiltHeadsParams* p, ParamSet* set);
/// The core configuration these parameters and heads describe ("" or a sentence in *error).
sim::PanTiltRigConfig toRigConfig(const PanTiltHeadsParams& p,
                                  const std::vector<PanTiltHeadConfig>& heads, std::string* error);

/// The tf2 chain of one head at joint angles q (pan, tilt) [rad]: table -> base -> pan -> tilt
/// -> optical; composed, they equal PanTiltKinematics::cameraPose(q).
std::vector<geometry_msgs::TransformStamped> headTransforms(
    const pantilt::PanTiltKinematics& kin, const Eigen::Vector2d& q, const std::string& head,
    const std::string& table_frame, const ros::Time& stamp);

/// Checks a command message: "" or the reason; on success *qdot holds (pan, tilt) [rad/s].
std::string parseHeadCommand(const sensor_msgs::JointState& m, std::vector<double>* qdot);

class PanTiltHeadsSim {
 public:
  /// Reads the heads from `nh`'s `pantilt/` (simulation keys: `pnh`'s `~pantilt/` overrides)
  /// and advertises under `nh`; throws std::runtime_error naming the bad parameter.
  PanTiltHeadsSim(ros::NodeHandle nh, ros::NodeHandle pnh, const std::string& table_frame,
                  std::uint64_t seed);
  /// One simulator frame at t [s] with the ball's true state (nullptr: none in flight):
  /// advances the heads, publishes in exposure order each head's tf, its view when it sees the
  /// ball (every N-th frame) and its joint state, stamped at the head's exposure.
  void frame(double t, const physics::BallState* ball);
  /// Image mode: waits (wall time, at most ~pantilt/wait_commands) until every head with a
  /// connected tracker has sent a command stamped at its head's latest exposure (t, or before t
  /// for a staggered head).
  void waitForCommands(double t);

 private:
  void onCommand(std::size_t h, const sensor_msgs::JointState::ConstPtr& m);
  PanTiltHeadsParams params_;
  std::string frame_;
  std::unique_ptr<sim::PanTiltRig> rig_;
  std::mt19937_64 rng_;
  std::unique_ptr<image_transport::ImageTransport> it_;
  std::vector<image_transport::Publisher> image_pubs_;
  std::vector<ros::Publisher> info_pubs_, joint_pubs_;
  std::vector<ros::Subscriber> command_subs_;
  tf2_ros::TransformBroadcaster tf_;
  std::mutex mutex_;
  std::condition_variable commanded_;
  std::vector<double> last_command_stamp_;
  long frames_ = 0;
};

}  // namespace bridge
}  // namespace topspin
