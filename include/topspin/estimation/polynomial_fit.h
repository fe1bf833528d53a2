/// @file Chen et al. 2010 (000) initial-state estimation: least-squares polynomial fit of the
/// first observed points (eq 29-31), position, velocity, acceleration and jerk from its
/// derivatives, and the spin from the flight model (eq 32-33).
#pragma once

#include <Eigen/Core>

#include "topspin/estimation/estimate.h"
#include "topspin/physics/model.h"

namespace topspin {
namespace estimation {

/// A polynomial fit and its derivatives at one time.
struct PolynomialFit {
  double t = 0.0;                               ///< evaluation time [s]
  Eigen::Vector3d p = Eigen::Vector3d::Zero();  ///< [m]
  Eigen::Vector3d v = Eigen::Vector3d::Zero();  ///< [m/s]
  Eigen::Vector3d a = Eigen::Vector3d::Zero();  ///< [m/s^2]
  Eigen::Vector3d j = Eigen::Vector3d::Zero();  ///< jerk [m/s^3]
  double rms = 0.0;                             ///< RMS residual of the fit [m]
  double sigma_a = 0.0;  ///< standard error of a per axis, from the residuals [m/s^2]
  double sigma_j = 0.0;  ///< standard error of the jerk per axis [m/s^3]
};

/// 000 eq (29)-(31): fits p_n(t) = Σ α_k t^k (k = 0..degree) to the observations by linear least
/// squares (time centred and scaled for conditioning) and evaluates it and its first three
/// derivatives at t_eval. Returns false when there are fewer than degree + 1 samples.
bool fitPolynomial(const Observations& obs, int degree, double t_eval, PolynomialFit* out);

/// 000 eq (32)-(33): the spin ω solving, in the least-squares sense,
///   k_m ω × v = a + k_d |v| v + g ẑ                     (32)
///   k_m ω × a = ȧ + k_d (d|v|/dt v + |v| a)             (33, time derivative of 32)
/// for velocity v [m/s], acceleration a [m/s^2], jerk ȧ [m/s^3], drag k_d [1/m], lift k_m [-],
/// gravity g [m/s^2].
/// The rows of (32) and (33) are weighted by w32 and w33 (e.g. the inverse standard errors of
/// a and ȧ, so that the noisier jerk does not swamp the acceleration; 1, 1 is the paper's
/// unweighted stack).
Eigen::Vector3d chenSpin(const Eigen::Vector3d& v, const Eigen::Vector3d& a,
                         const Eigen::Vector3d& jerk, double k_d, double k_m, double g,
                         double w32 = 1.0, double w33 = 1.0);

struct ChenConfig {
  int degree = 3;  ///< polynomial degree n (>= 3: eq 33 needs the jerk)
};

/// Chen's method on a window: fit at the window centre, spin from eq (32)-(33) with the model's
/// drag and lift factors (for spin-axis-dependent coefficients, cos φ from a first pass), then
/// the state carried to the last observed time with the flight model (RK4).
TrajectoryEstimate chenEstimate(const Observations& obs, const physics::Model& model,
                                const ChenConfig& config = {});

}  // namespace estimation
}  // namespace topspin
