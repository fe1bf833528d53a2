/// @file The pan-tilt tracking law: ViSP image-based visual servoing (vpServo, eye-in-hand
/// with the head's Jacobian, on a vpFeaturePoint of the ball's image point toward the image
/// centre) plus feed-forward from the predicted trajectory: the chord of the predicted aim over
/// the period the command acts on (through the arc's bounce), the prediction's own error rate
/// as measured in the last three images, and the measured image point moved forward over the
/// command latency, the whole planned a few periods ahead within the head's acceleration limit
/// (pantilt/joint_preview.h). Before the ball is in view the head points at the predicted position, no
/// faster than its acceleration limit lets it stop there.
#pragma once

#include <functional>
#include <memory>
#include <optional>
#include <string>

#include <Eigen/Core>

#include "topspin/vision/long_lens.h"
#include "topspin/pantilt/pan_tilt.h"

namespace topspin {
namespace pantilt {

struct PanTiltServoConfig {
  double lambda = 60.0;         ///< servo gain [1/s] (half the error per 120 Hz period)
  double pointing_gain = 60.0;  ///< gain toward the predicted position without an image [1/s]
  double lost_after = 0.1;      ///< no image point for this long: "ball lost" [s]
  double period = 1.0 / 120.0;  ///< control period: a command holds this long [s]
  /// Share of the prediction's measured error rate (the ball's measured aim rate minus the
  /// predicted one over the last three images: two rates, minmod) added to the command: the
  /// image takes over the velocity where the prediction drifts off the ball (after a bounce it
  /// mispredicted); 0 off [-].
  double image_rate_gain = 1.0;
  /// Periods whose commands are planned within the head's acceleration limit
  /// (pantilt::previewCommand along the predicted aim, one more period at the law's velocity;
  /// the head's exposures in them count): a bounce's turn starts before the contact. 0 = off,
  /// the law's velocity sent as is [-].
  int preview_periods = 2;
  /// "" when usable, else a sentence naming the bad field.
  std::string validate() const;
};

/// The predicted ball position at a time [s] -> table frame [m]; empty when no prediction.
using BallPredictor = std::function<std::optional<Eigen::Vector3d>(double t)>;

enum class TrackingMode { kServo, kPointing, kLost };
const char* toString(TrackingMode m);

/// One control cycle's result (for diagnostics).
struct ServoOutput {
  Eigen::Vector2d qdot = Eigen::Vector2d::Zero();  ///< joint velocity command [rad/s]
  TrackingMode mode = TrackingMode::kLost;
  double error_px = -1.0;      ///< measured image distance ball-centre to image centre [px]
  bool at_joint_limit = false; ///< a joint is at its limit: the ball may leave the view
  std::string message;
};

class PanTiltServo {
 public:
  PanTiltServo(const vision::LongLensIntrinsics& camera, const PanTiltServoConfig& config);
  ~PanTiltServo();
  PanTiltServo(const PanTiltServo&) = delete;
  PanTiltServo& operator=(const PanTiltServo&) = delete;

  /// One cycle at time t [s]: `ball_px` the ball's measured image point [px] in the frame
  /// exposed at t (nullopt: not seen), `head` the head as known now, `predict` the trajectory
  /// prediction. Returns the command to send now.
  ServoOutput update(double t, const std::optional<Eigen::Vector2d>& ball_px,
                     const PanTiltHead& head, const BallPredictor& predict);

 private:
  struct Impl;
  struct Cycle;  ///< one update's instants, prediction and feed-forward
  /// The update's named steps (pan_tilt_servo.cpp).
  Eigen::Vector2d measuredErrorRate(Cycle& c, const Eigen::Vector2d& ball_px);
  Eigen::Vector2d servoOnImage(const Cycle& c, const Eigen::Vector2d& ball_px,
                               const Eigen::Vector2d& q_late);
  Eigen::Vector2d pointAtPrediction(const Cycle& c, const Eigen::Vector2d& q_late) const;
  void previewWithinAcceleration(const Cycle& c, ServoOutput* out) const;
  std::unique_ptr<Impl> impl_;
};

}  // namespace pantilt
}  // namespace topspin
