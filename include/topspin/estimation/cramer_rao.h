/// @file Cramér-Rao bound of a fit window: the Fisher information of the state x(t₀) = [p, v, ω]
/// carried by positions observed at given times with white Gaussian noise σ per axis, the bound
/// it sets on the state at the window's last sample, and (through the predictor's linearisation)
/// on the predicted bounce and hit points. No unbiased estimator from the same samples does
/// better; with a spin prior the bound is the Bayesian one (information of the data plus the
/// prior's).
#pragma once

#include <vector>

#include <Eigen/Core>

#include "topspin/estimation/flight_dynamics.h"
#include "topspin/estimation/predictor.h"
#include "topspin/physics/model.h"

namespace topspin {
namespace estimation {

/// What the window's samples tell about x(t₀).
struct WindowInformation {
  /// I = Σᵢ Jᵢᵀ Jᵢ / σ², Jᵢ = ∂p(tᵢ)/∂x(t₀) (9x9 over [p, v, ω] in SI units).
  Matrix9 fisher = Matrix9::Zero();
  Matrix9 phi_last = Matrix9::Identity();  ///< Φ(t_last, t₀) = ∂x(t_last)/∂x(t₀)
  State9 x_last = State9::Zero();          ///< the true state at the last sample
  double t_last = 0.0;                     ///< [s]
  int bounces = 0;                         ///< table bounces inside the window
};

/// Fisher information of x(t₀) = x0 (t₀ = times[0]) from positions at `times` [s] with noise σ
/// per axis `sigma` [m], Jacobians through the RK4 flow with its bounces (step `max_step` [s]).
WindowInformation windowInformation(const physics::Model& model, const std::vector<double>& times,
                                    const State9& x0, double sigma, double max_step = 0.005);

/// Bound on the covariance of x(t_last): Φ (I + I_prior)⁻¹ Φᵀ. `spin_known`: ω is given exactly
/// (only the [p, v] block of I is inverted; the spin rows and columns are 0). Otherwise
/// `spin_prior_information` [(s/rad)²] is added to the spin block (zero: the bound of an
/// estimator without a prior; the flight alone barely sees the spin along the velocity, so
/// that bound is then very large in that direction).
Matrix9 stateBound(const WindowInformation& info, bool spin_known,
                   const Eigen::Matrix3d& spin_prior_information = Eigen::Matrix3d::Zero());

/// The bounce and hit points' covariance bounds: the predictor run from the true state at the
/// last sample with the bound as its covariance.
Prediction predictionBound(const physics::Model& model, const WindowInformation& info,
                           const Matrix9& bound, const PredictionRequest& request);

/// Mean absolute error of a zero-mean Gaussian error of variance `variance` [m²]: √(2 var / π)
/// [m], the floor the bound sets on a benchmark's mean absolute error.
double meanAbsoluteFloor(double variance);

}  // namespace estimation
}  // namespace topspin
