/// @file From a state and its covariance: the predicted arc, first bounce, hit point and time at a
/// configurable plane, and their covariances (linearised through the flight and rebound models).
#pragma once

#include <vector>

#include "topspin/estimation/ekf.h"
#include "topspin/physics/propagator.h"

namespace topspin {
namespace estimation {

struct PredictionRequest {
  physics::HitPlane plane;   ///< default x = -1.37 (the robot's end line)
  double horizon = 1.5;      ///< longest prediction [s]
  double arc_dt = 0.01;      ///< spacing of the returned arc samples [s]
  double integration_dt = 0.01;  ///< RK4 step [s]
  bool with_covariance = true;
};

struct Prediction {
  bool ok = false;
  std::string message;                 ///< why not ok
  std::vector<physics::BallState> arc;  ///< from the start state to the hit (or horizon)
  bool has_bounce = false;
  bool bounce_on_table = false;
  physics::BallState bounce;           ///< incident state at the first bounce
  Eigen::Matrix3d bounce_cov = Eigen::Matrix3d::Zero();  ///< position covariance [m^2]
  double bounce_time_sigma = 0.0;      ///< [s]
  bool has_hit = false;
  physics::BallState hit;              ///< state at the hitting plane
  Eigen::Matrix3d hit_cov = Eigen::Matrix3d::Zero();     ///< position covariance [m^2]
  double hit_time_sigma = 0.0;         ///< [s]
};

/// Predicts from `state` (covariance `cov`, 9x9 over [p, v, ω]) with `model`.
Prediction predict(const physics::Model& model, const physics::BallState& state,
                   const StateCovariance& cov, const PredictionRequest& request);

}  // namespace estimation
}  // namespace topspin
