/// @file The EKF's two steps on a bare filter point (time, x̂, P): the time update through the
/// flight model (with or without table bounces) and the position measurement update with its
/// Mahalanobis gate. BallEkf and the bounce hypotheses (bounce_hypothesis.h) share them.
#pragma once

#include <Eigen/Core>

#include "topspin/estimation/ekf.h"
#include "topspin/estimation/flight_dynamics.h"
#include "topspin/physics/model.h"

namespace topspin {
namespace estimation {

/// The filter at one instant.
struct EkfPoint {
  double t = 0.0;                                 ///< [s]
  StateVector x = StateVector::Zero();            ///< x̂ = [p, v, ω] [m, m/s, rad/s]
  StateCovariance P = StateCovariance::Zero();    ///< P
};

/// The spin input (used when spin is not state): ω [rad/s] and its covariance [rad²/s²].
struct SpinInput {
  Eigen::Vector3d w = Eigen::Vector3d::Zero();
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
};

/// Model, constants and configuration the steps need.
struct EkfModel {
  EkfModel(const physics::Model& m, const EkfConfig& cfg)
      : model(m), config(cfg), c(dynamicsConstants(m.flight)) {}
  physics::Model model;
  EkfConfig config;
  DynamicsConstants c;
  /// Contact height of the ball centre, surface + r [m].
  double contactZ() const { return model.table.surface_z + model.flight.ball.radius; }
};

/// Q for a step of dt [s]: white acceleration noise (per axis [[dt³/3, dt²/2], [dt²/2, dt]] q²)
/// and a spin random walk when spin is state.
StateCovariance processNoise(const EkfConfig& config, double dt);

/// Time update to t1 [s]: x̂⁻ = φ(x̂), P⁻ = F P Fᵀ + Q. With `bounces` the flow crosses the table
/// where the ball reaches it (saltation matrix, rebound uncertainty bounce_velocity_sigma);
/// without, it flies through (a hypothesis places the contact itself). Returns true on a bounce.
bool predictStep(const EkfModel& m, const SpinInput& spin, double t1, bool bounces, EkfPoint* f);

/// Measurement update with H = [I₃ 0 0]: returns the NIS yᵀ S⁻¹ y, or -1 when `gate` and it
/// exceeds config.gate_chi2 (then *f is unchanged).
double updateStep(const EkfModel& m, const Eigen::Vector3d& z, const Eigen::Matrix3d& R, bool gate,
                  EkfPoint* f);

/// Normalised innovation squared of z against the point, without updating.
double innovationNis(const EkfPoint& f, const Eigen::Vector3d& z, const Eigen::Matrix3d& R);

}  // namespace estimation
}  // namespace topspin
