/// @file Pure converters between topspin messages and core types (no node handle, no master),
/// with the validation every incoming message goes through (docs/design/contracts.md section 10).
#pragma once

#include <string>

#include <Eigen/Core>
#include <geometry_msgs/Point.h>
#include <geometry_msgs/Vector3.h>
#include <ros/time.h>

#include <topspin/BallObservation.h>
#include <topspin/BallSpin.h>
#include <topspin/BallState.h>
#include <topspin/BrandObservation.h>
#include <topspin/PredictedTrajectory.h>
#include <topspin/RacketCommand.h>
#include <topspin/ReboundParameters.h>

#include "topspin/estimation/ekf.h"
#include "topspin/estimation/predictor.h"
#include "topspin/physics/types.h"
#include "topspin/physics/rebound_law.h"
#include "topspin/sim/return_score.h"

namespace topspin {
namespace bridge {

/// A position measurement in core form.
struct Observation {
  double t = 0.0;                               ///< exposure time [s]
  Eigen::Vector3d p = Eigen::Vector3d::Zero();  ///< ball centre [m]
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();  ///< covariance [m^2]
  std::string frame = "table";
};

/// Metadata of a filtered state beyond the core BallState.
struct StateInfo {
  int trajectory_id = 0;
  int bounces = 0;
  uint8_t phase = topspin::BallState::PHASE_UNKNOWN;
  bool spin_valid = false;
  double nis = 0.0;  ///< [-]
};

/// Spin in core form.
struct Spin {
  double t = 0.0;                               ///< [s]
  Eigen::Vector3d w = Eigen::Vector3d::Zero();  ///< [rad/s]
  Eigen::Matrix3d cov = Eigen::Matrix3d::Identity();  ///< [(rad/s)^2]
  uint8_t method = topspin::BallSpin::METHOD_TRAJECTORY;
  double confidence = 1.0;
  int trajectory_id = -1;
};

/// One camera's brand reading in core form (001 section III-IV).
struct BrandReading {
  double t = 0.0;                                     ///< exposure time [s]
  std::string camera_frame;                           ///< optical frame of the camera
  Eigen::Vector3d direction = Eigen::Vector3d::UnitX();  ///< ball centre -> brand, unit [-]
  std::string direction_frame = "table";              ///< frame of `direction`
  double pixel_u = 0.0, pixel_v = 0.0;                ///< brand centre in the image [px]
  double ball_u = 0.0, ball_v = 0.0;                  ///< ball centre in the image [px]
  double ball_radius_px = 0.0;                        ///< apparent ball radius [px]
  double confidence = 0.0;                            ///< [0..1]
};

ros::Time toRosTime(double t);
/// A point / vector message of an Eigen vector (same units and frame).
geometry_msgs::Point toPointMsg(const Eigen::Vector3d& v);
geometry_msgs::Vector3 toVector3Msg(const Eigen::Vector3d& v);
double toSec(const ros::Time& t);

topspin::BallObservation toMsg(const Observation& o, const std::string& source = "sim");
/// Converts and validates: finite stamp and position, symmetric positive-definite covariance.
/// Returns "" or a sentence naming the bad field (nothing is written to *o then).
std::string fromMsg(const topspin::BallObservation& m, Observation* o);

topspin::BallState toMsg(const physics::BallState& s, const estimation::StateCovariance& cov,
                         const StateInfo& info, const std::string& frame = "table");
std::string fromMsg(const topspin::BallState& m, physics::BallState* s,
                    estimation::StateCovariance* cov, StateInfo* info);

topspin::BrandObservation toMsg(const BrandReading& b);
/// Converts and validates: non-zero stamp, both frames named, a finite unit direction (norm
/// within 1e-3 of 1; stored normalised), finite pixels, positive ball radius, confidence in
/// [0, 1]. Returns "" or a sentence naming the bad field (nothing is written to *b then).
std::string fromMsg(const topspin::BrandObservation& m, BrandReading* b);

topspin::BallSpin toMsg(const Spin& s, const std::string& frame = "table");
std::string fromMsg(const topspin::BallSpin& m, Spin* s);

/// The predictor's output; `start` is the state it started from.
topspin::PredictedTrajectory toMsg(const estimation::Prediction& p,
                                   const topspin::BallState& start,
                                   const physics::HitPlane& plane,
                                   const std::string& frame = "table");

topspin::ReboundParameters toMsg(const rebound::ReboundParams& p, int samples, double rms,
                                 bool learnt, double stamp);
/// Applies the message onto *p (its radius and inertia factor are kept); validates.
std::string fromMsg(const topspin::ReboundParameters& m, rebound::ReboundParams* p);
/// A racket command as the simulator executes and the scorer scores it; "" or why it is refused
/// (a feasible command with a non-finite or non-unit normal, a non-finite velocity).
std::string fromMsg(const topspin::RacketCommand& m, sim::ReturnCommandRecord* c);

}  // namespace bridge
}  // namespace topspin
