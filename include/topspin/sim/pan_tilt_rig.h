/// @file The simulated pan-tilt heads of the scene (001 section III): two heads, one on each side
/// of the table, each a vision::PanTiltHead (joint, velocity and acceleration limits, command
/// latency) carrying a long-lens camera that films the ball with its brand patch turning with
/// the true spin (sim::renderBrandView). Velocity commands are validated (size, finite, stale)
/// before they reach a head. No ROS: the BallSimulator's heads helper converts at the edge.
#pragma once

#include <optional>
#include <random>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include "topspin/physics/types.h"
#include "topspin/sim/brand_render.h"
#include "topspin/vision/pan_tilt.h"

namespace topspin {
namespace sim {

struct PanTiltRigConfig {
  /// Head names (the `<name>/...` namespaces); one per entry of `heads`.
  std::vector<std::string> names = {"pantilt_left", "pantilt_right"};
  /// Head bases in the table frame; default vision::defaultPanTiltLayout() (001's layout).
  std::vector<vision::PanTiltKinematics> heads;
  vision::PanTiltLimits limits;
  /// Per-head limits (entry h for head h); empty: every head has `limits`.
  std::vector<vision::PanTiltLimits> head_limits;
  BrandRenderConfig render;        ///< long-lens camera, brand, light, exposure
  double command_timeout = 0.05;   ///< a command stamped longer ago than this is stale [s]
  /// Initial aim point of every head, table frame [m].
  Eigen::Vector3d home = Eigen::Vector3d(0.0, 0.0, 0.25);
  PanTiltRigConfig();
  /// "" when usable, else a sentence naming the bad field.
  std::string validate() const;
};

class PanTiltRig {
 public:
  explicit PanTiltRig(const PanTiltRigConfig& config);
  std::size_t size() const { return heads_.size(); }
  const PanTiltRigConfig& config() const { return config_; }

  /// Validates a joint velocity command (pan, tilt) [rad/s] for head h, stamped `t_stamp`,
  /// received at `t_now` [s]; a valid one is sent to the head at max(t_stamp, head time) and
  /// acts after the latency. Returns "" or why it was ignored (nothing changes then).
  std::string command(std::size_t h, double t_now, double t_stamp, const std::vector<double>& qdot);

  /// Advances every head to t [s] and the ball to its true state `ball` at t (nullptr: no
  /// ball in flight). The orientation is integrated from the true spin between calls.
  void advanceTo(double t, const physics::BallState* ball);

  const vision::PanTiltHead& head(std::size_t h) const { return heads_[h]; }
  /// The ball centre's true pixel in head h's image at the current joint state; nullopt when
  /// no ball or behind the camera.
  std::optional<Eigen::Vector2d> ballPixel(std::size_t h) const;
  /// True when some of the ball's disc lies in head h's image.
  bool inView(std::size_t h) const;
  /// Renders head h's long-lens view now (8-bit grey); rng may be null (no noise).
  cv::Mat render(std::size_t h, std::mt19937_64* rng) const;
  /// The ball's true orientation (body -> table) now.
  const Eigen::Quaterniond& ballOrientation() const { return q_ball_; }

 private:
  PanTiltRigConfig config_;
  std::vector<vision::PanTiltHead> heads_;
  bool have_ball_ = false;
  physics::BallState ball_;
  Eigen::Quaterniond q_ball_ = Eigen::Quaterniond::Identity();
};

}  // namespace sim
}  // namespace topspin
