/// @file One pan-tilt head's tracking policy (what topspin/PanTiltTracker runs, without ROS):
/// the start state that leads the head (pantilt::judgeStart), the prediction extended with the
/// flight model (predicted()), the ball located in each long-lens image around its predicted
/// image point (else the full frame), the line of sight leading where the prediction is
/// missing or disagrees with the image (pantilt::SightLinePredictor), ~home after home_after
/// without either, and one servo cycle per image or joint state (pantilt::PanTiltServo). The
/// caller converts messages, gates stamps and publishes the cycle's command.
#pragma once

#include <memory>
#include <optional>
#include <string>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "topspin/pantilt/pan_tilt.h"
#include "topspin/pantilt/pan_tilt_servo.h"
#include "topspin/pantilt/sight_line_predictor.h"
#include "topspin/pantilt/tracker_start.h"
#include "topspin/physics/model.h"
#include "topspin/physics/propagator.h"
#include "topspin/vision/long_lens.h"

namespace topspin {
namespace pantilt {

struct TrackerConfig {
  /// The tracking law; servo.period is the camera and control period (1 / rate) [s].
  PanTiltServoConfig servo;
  double prediction_timeout = 0.2;  ///< a start state older than this is not extended [s]
  double max_velocity_sigma = 0.3;  ///< judgeStart's limit on the start's velocity σ [m/s]
  /// The image point farther than this from the predicted one: the line of sight leads [px].
  double max_prediction_px = 15.0;
  double home_after = 0.3;          ///< look at `home` after this long without a usable start [s]
  double search_px = 120.0;         ///< half-size of the search window around the prediction [px]
  double ball_radius = 0.02;        ///< r [m]
  Eigen::Vector3d home = Eigen::Vector3d(0.0, 0.0, 0.25);  ///< table frame [m]
  /// "" when usable, else a sentence naming the bad field.
  std::string validate() const;
};

/// One control cycle: the servo's output (with the tracker's notes in its message) and what
/// led it.
struct TrackerCycle {
  ServoOutput out;
  bool led_by_sight = false;    ///< the line of sight, not the prediction, led the head
  bool beyond_velocity = false; ///< the command exceeds the head's velocity limit
};

class Tracker {
 public:
  /// `kinematics` and `limits`: the head's base pose and limits (its description); `model`
  /// extends the start states.
  Tracker(const TrackerConfig& config, const physics::Model& model,
          const PanTiltKinematics& kinematics, const PanTiltLimits& limits);

  /// The long-lens camera's intrinsics (validated by the caller: K.validate() == ""); the
  /// servo is rebuilt when they change.
  void setCamera(const vision::LongLensIntrinsics& K);
  bool haveCamera() const { return have_camera_; }
  /// True once camera_info came; the head's model is then made (if no joint state made it).
  bool readyForImages();

  /// The measured joint state q [rad], qdot [rad/s] at t [s]; a cycle (ball not in view) when
  /// none ran for 3/4 of a period.
  std::optional<TrackerCycle> joints(double t, const Eigen::Vector2d& q, const Eigen::Vector2d& qdot);

  /// A start state (the filter's state or its prediction's start); the newest usable one
  /// leads (judgeStart). Without a valid spin the arc is flown without spin.
  StartUse takeStart(const TrackerStart& next, bool spin_valid);

  /// The ball at t [s] from the start in use (table frame [m]): nullopt without one, past
  /// prediction_timeout, more than 0.05 s before the start, or (before it) across the table.
  std::optional<Eigen::Vector3d> predicted(double t) const;

  /// The long-lens image exposed at t [s] (8-bit grey; requires readyForImages()): the ball is
  /// located around its predicted image point (else in the full frame) and one cycle runs.
  /// nullopt: the image is older than the joint state by more than a period (dropped).
  std::optional<TrackerCycle> image(double t, const cv::Mat& gray);

  /// One control cycle at t [s] with the ball's image point (nullopt: not seen); sends the
  /// command to the head's model.
  TrackerCycle cycle(double t, const std::optional<Eigen::Vector2d>& px);

  bool haveHead() const { return head_ != nullptr; }
  /// The head's model (nullptr before the first joint state or image).
  const PanTiltHead* head() const { return head_.get(); }
  /// The line-of-sight predictor (its last depth along the ray, for the rviz marker).
  const SightLinePredictor& sight() const { return sight_; }
  const TrackerConfig& config() const { return cfg_; }

 private:
  void ensureHead();

  TrackerConfig cfg_;
  physics::Model model_;
  physics::Propagator prop_;
  PanTiltKinematics kinematics_;
  PanTiltLimits limits_;
  vision::LongLensIntrinsics K_;
  bool have_camera_ = false, have_joints_ = false;
  std::unique_ptr<PanTiltHead> head_;
  std::unique_ptr<PanTiltServo> servo_;
  SightLinePredictor sight_;
  bool trust_prediction_ = true;  ///< the last image agreed with the prediction
  double last_image_t_ = -1e300;  ///< [s]
  double last_cycle_ = -1e300;    ///< [s]
  bool have_start_ = false;
  physics::BallState start_;      ///< the start in use
  int start_id_ = -1;             ///< its trajectory id (a new one: the filter restarted)
  double last_usable_ = -1e300;   ///< time of the last usable start [s]
};

}  // namespace pantilt
}  // namespace topspin
