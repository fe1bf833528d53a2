/// @file Our estimator: the trajectory mismatch of 002 eq (14) minimised with Ceres
/// (Levenberg-Marquardt, Huber loss per observation) jointly over the initial position,
/// velocity and full 3-D spin, with Jacobians by forward-mode differentiation through every RK4
/// stage and the saltation matrix at table bounces, so a window may contain a bounce. A weak
/// prior on ω keeps the unobservable spin component (along the velocity) at the prior.
/// Warm-started from the previous fit when fitted frame after frame.
#pragma once

#include <Eigen/Core>

#include "topspin/estimation/estimate.h"
#include "topspin/estimation/window_flow.h"
#include "topspin/physics/model.h"

namespace topspin {
namespace estimation {

struct TrajectoryFitConfig {
  double noise_sigma = 0.002;     ///< position noise σ per axis [m] (residual scale)
  double huber_sigmas = 3.0;      ///< Huber threshold in units of σ [-]
  bool estimate_spin = true;      ///< false: ω fixed at spin_prior (the `none`/`given` cases)
  Eigen::Vector3d spin_prior = Eigen::Vector3d::Zero();  ///< prior mean of ω [rad/s]
  double spin_prior_sigma = 100.0;  ///< prior σ of ω [rad/s]
  /// Prior σ of the spin component along the velocity when the window has no bounce (the
  /// flight alone barely sees it) [rad/s].
  double spin_parallel_sigma = 30.0;
  /// Optional, off by default: a full prior covariance of ω (e.g. learnt from recordings,
  /// tune/spin_prior.h) used instead of spin_prior_sigma / spin_parallel_sigma [(rad/s)^2].
  bool spin_prior_full = false;
  Eigen::Matrix3d spin_prior_covariance = Eigen::Matrix3d::Identity() * 1e4;
  /// The reported covariance is the MAP's error covariance over the noise and the spin
  /// population (spin_prior_sigma isotropic, or the full prior, or spin_population when given),
  /// K (H + Λ Σ_p Λ) K with K = (H + Λ)⁻¹ and Λ the fit's prior information: σ∥ shrinks the
  /// along-velocity component harder than the population, and its error there is the
  /// population's (issue 14: the NEES of the spin). false: the Bayesian K alone, honest only
  /// when the prior is the population.
  bool population_covariance = true;
  /// The spin population's covariance, when known (a simulated world, a learnt one), instead
  /// of the prior's [(rad/s)^2]; its mean is the prior mean.
  bool spin_population_given = false;
  Eigen::Matrix3d spin_population = Eigen::Matrix3d::Zero();
  int max_iterations = 30;        ///< LM iterations per cold-started fit
  /// LM iterations of a fit warm-started from the previous frame's solution (0: max_iterations).
  /// Near the minimum one Gauss-Newton step absorbs the new sample; when that step was rejected
  /// or its cost decrease still exceeds warm_tolerance, the fit goes on up to max_iterations.
  int warm_iterations = 1;
  /// Cost decrease (½ Σ |r|², r in units of σ) of the last warm step above which the fit goes
  /// on [-]: below it the step moved the state by less than its uncertainty.
  double warm_tolerance = 0.5;
  /// After a full solve without a bounce in the window whose spin has less than
  /// second_start_below ⊥ the horizontal velocity (where 002's cos φ is undefined and the cost
  /// of spin-axis-dependent coefficients discontinuous), also start from the spin of 000 eq (32)
  /// fitted over the whole window, and keep the lower cost (escapes that wrong basin).
  bool second_start = true;
  double second_start_below = 25.0;  ///< [rad/s]
  /// The second start runs only when its spin differs from the solution's by more [rad/s].
  double second_start_distance = 20.0;
  double max_step = 0.01;         ///< RK4 step [s]
  size_t max_window = 0;          ///< fit only the newest samples (0: all)
  bool warm_start = true;         ///< start from the previous fit when there is one
};

/// What the last successful fit with the spin free says about ω at the window's first sample
/// t₀, where the prior acts (for the evidence of the spin, spin_evidence.h).
struct SpinPosterior {
  bool valid = false;                  ///< the last fit succeeded with the spin free
  Eigen::Vector3d spin = Eigen::Vector3d::Zero();  ///< MAP ω at t₀ [rad/s]
  /// Marginal posterior covariance of ω at t₀ (data at config.noise_sigma, plus the prior)
  /// [(rad/s)^2].
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
  Eigen::Matrix3d prior_information = Eigen::Matrix3d::Zero();  ///< [1/(rad/s)^2]
  Eigen::Vector3d prior_mean = Eigen::Vector3d::Zero();  ///< [rad/s]
  double noise_sigma = 0.0;  ///< the σ the covariance was formed with (config) [m]
};

class TrajectoryFitter {
 public:
  TrajectoryFitter(const physics::Model& model, const TrajectoryFitConfig& config = {});
  /// Fits the observations; the state is reported at the last observed time with its
  /// covariance (Gauss-Newton, scaled by the residual σ).
  TrajectoryEstimate fit(const Observations& obs);
  /// Forgets the warm start.
  void reset() {
    has_prev_ = false;
    flow_ = WindowFlow();
  }
  const TrajectoryFitConfig& config() const { return config_; }
  TrajectoryFitConfig& config() { return config_; }
  /// The spin posterior of the last fit (valid only when it succeeded with the spin free).
  const SpinPosterior& lastSpinPosterior() const { return posterior_; }

 private:
  physics::Model model_;
  TrajectoryFitConfig config_;
  bool has_prev_ = false;
  double prev_t0_ = 0.0;
  Eigen::Matrix<double, 9, 1> prev_x0_ = Eigen::Matrix<double, 9, 1>::Zero();
  WindowFlow flow_;             ///< the last window's flow, reused by the next frame
  double flow_max_step_ = 0.0;  ///< the RK4 step flow_ was made with [s]
  SpinPosterior posterior_;
};

/// One-shot convenience: a fresh fitter on the observations.
TrajectoryEstimate fitTrajectory(const Observations& obs, const physics::Model& model,
                                 const TrajectoryFitConfig& config = {});

}  // namespace estimation
}  // namespace topspin
