/// @file The simulated pan-tilt heads of the scene (001 section III): two heads, one on each side
/// of the table, each a pantilt::PanTiltHead (joint, velocity and acceleration limits, command
/// latency) carrying a long-lens camera that films the ball with its brand patch turning with
/// the true spin (sim::renderBrandView). Velocity commands are validated (size, finite, stale)
/// before they reach a head. No ROS: the BallSimulator's heads helper converts at the edge.
#pragma once

#include <cmath>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include "topspin/physics/types.h"
#include "topspin/sim/brand_render.h"
#include "topspin/pantilt/pan_tilt.h"

namespace topspin {
namespace sim {

struct PanTiltRigConfig {
  /// Head names (the `<name>/...` namespaces); one per entry of `heads`.
  std::vector<std::string> names = {"pantilt_left", "pantilt_right"};
  /// Head bases in the table frame; default pantilt::defaultPanTiltLayout() (001's layout).
  std::vector<pantilt::PanTiltKinematics> heads;
  pantilt::PanTiltLimits limits;
  /// Per-head limits (entry h for head h); empty: every head has `limits`.
  std::vector<pantilt::PanTiltLimits> head_limits;
  BrandRenderConfig render;        ///< long-lens camera, brand, light, exposure
  double command_timeout = 0.05;   ///< a command stamped longer ago than this is stale [s]
  /// Hardware-trigger phase of each head as a share of the frame period, in [0, 1) [-] (as
  /// sim::BrandSceneConfig::trigger_offset): head h exposes at t_prev + trigger_offset[h]
  /// (t - t_prev) between two advanceTo() calls at t_prev and t. Default: head 1 half a frame
  /// after head 0, so that the brand is read at two interleaved phases. Missing entries are 0.
  std::vector<double> trigger_offset = {0.0, 0.5};
  /// Every head's frame n (the n-th advanceTo() call that moves time) is exposed a further
  /// trigger_jitter[n mod size] of the frame earlier (as sim::BrandSceneConfig::trigger_jitter):
  /// an unstaggered head at t - jitter (t - t_prev), a staggered one at t_prev + (offset -
  /// jitter) (t - t_prev). Non-uniform frame spacing at the same mean rate, so that a rate
  /// alias must fit every spacing even when one head alone reads the brand. Empty or all 0:
  /// uniform frames. Entries in [0, 1), not above a staggered head's offset.
  std::vector<double> trigger_jitter = {0.0, 0.1};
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

  /// Advances the heads and the ball to the frame at t [s], `ball` the true state at t (nullptr:
  /// no ball in flight). The orientation is integrated from the true spin between calls. A head
  /// with trigger offset 0 (and no jitter) exposes at t; a staggered head is advanced only to its own exposure
  /// t_prev + offset (t - t_prev) and sees the ball interpolated there (sim::stateBetween, from
  /// the previous and this true state): nothing on the first call, across a bounce or when
  /// either state is missing.
  void advanceTo(double t, const physics::BallState* ball);
  /// Head h's latest exposure time [s] (its own clock: tf, joint state and image stamp);
  /// NaN before its first exposure.
  double exposureTime(std::size_t h) const;
  /// Head h's trigger offset as a share of the frame period [-].
  double triggerOffset(std::size_t h) const;

  const pantilt::PanTiltHead& head(std::size_t h) const { return heads_[h]; }
  /// The ball centre's true pixel in head h's image at its exposure; nullopt when no ball or
  /// behind the camera.
  std::optional<Eigen::Vector2d> ballPixel(std::size_t h) const;
  /// True when some of the ball's disc lies in head h's image.
  bool inView(std::size_t h) const;
  /// Renders head h's long-lens view at its exposure (8-bit grey); rng may be null (no noise).
  cv::Mat render(std::size_t h, std::mt19937_64* rng) const;
  /// The ball's true orientation (body -> table) at the last frame time t.
  const Eigen::Quaterniond& ballOrientation() const { return q_ball_; }

 private:
  PanTiltRigConfig config_;
  std::vector<pantilt::PanTiltHead> heads_;
  /// What one head sees at its exposure.
  struct Exposure {
    double t = std::nan("");
    bool have_ball = false;
    physics::BallState ball;
    Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
  };
  bool have_ball_ = false;
  physics::BallState ball_;
  Eigen::Quaterniond q_ball_ = Eigen::Quaterniond::Identity();
  double last_t_ = std::nan("");
  std::size_t frames_ = 0;  ///< advanceTo() calls that moved time: the frame index of the jitter
  std::vector<Exposure> exposure_;
};

}  // namespace sim
}  // namespace topspin
