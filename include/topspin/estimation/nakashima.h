/// @file Nakashima et al. (002) two-phase online estimator: phase 1 fits a quadratic to the
/// observed positions for the initial position (eq 6-8) until its termination rules hold;
/// phase 2 minimises the trajectory mismatch (eq 14) over q = [V ṗ_ini, W ω̃] (eq 13) with the
/// downhill simplex, the spin constrained perpendicular to the horizontal velocity (eq 10-12),
/// warm-started frame to frame (eq 15-16), until the ball is lower than 5 cm (p_z < 0.05 m).
#pragma once

#include <Eigen/Core>

#include "topspin/estimation/estimate.h"
#include "topspin/estimation/nelder_mead.h"
#include "topspin/physics/propagator.h"

namespace topspin {
namespace estimation {

struct NakashimaConfig {
  double V = 2.0;       ///< weight of ṗ_ini in q (eq 13) [s/m]
  double W = 5.0e-4;    ///< weight of ω̃ in q (eq 13) [s/rad]
  Eigen::Vector2d spin0{145.0, 145.0};  ///< ω̃⁰ of eq (15) [rad/s]
  double phase1_threshold = 1.0e-6;     ///< ‖c₀ₖ - c₀ₖ₋₁‖ ending phase 1 (rule i) [m]
  double phase1_net_x = 0.0;            ///< rule (ii): the ball has crossed x = this (table) [m]
  double stop_height = 0.05;            ///< phase 2 ends when p_z - surface < this [m]
  int min_phase1_samples = 4;           ///< samples before phase 1 may end
  NelderMeadOptions simplex{200, 1e-12, 1e-9};
  Eigen::Matrix<double, 5, 1> simplex_step =
      (Eigen::Matrix<double, 5, 1>() << 0.2, 0.2, 0.2, 0.025, 0.025).finished();  ///< in q
};

class NakashimaEstimator {
 public:
  NakashimaEstimator(const physics::Model& model, const NakashimaConfig& config = {});
  /// Feeds the next sample (time [s], position [m] in `table`); runs the phase it is in.
  /// Returns false (and changes nothing) for a non-finite sample or a time not increasing.
  bool addObservation(double t, const Eigen::Vector3d& p);
  /// 1 (initial position), 2 (velocity and spin), 3 (terminated: estimate frozen).
  int phase() const { return phase_; }
  /// Ends phase 1 now if it has not ended (used when the window is all there is).
  void forcePhase2();
  bool hasEstimate() const { return has_q_; }
  /// Estimated initial state at the first sample time (p_ini*, ṗ_ini, ω of eq 12).
  physics::BallState initialState() const;
  /// The estimate carried to time t [s] with the model (RK4, bounces applied).
  TrajectoryEstimate estimateAt(double t) const;
  int lastIterations() const { return last_iterations_; }

 private:
  void runPhase2();
  double cost(const Eigen::Matrix<double, 5, 1>& q) const;  // J₂,ₖ of eq (14)
  Eigen::Vector3d spinOf(const Eigen::Matrix<double, 5, 1>& q) const;  // eq (12)

  physics::Model model_;
  physics::Propagator prop_;
  NakashimaConfig config_;
  Observations obs_;
  int phase_ = 1;
  Eigen::Vector3d p_ini_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d c1_ = Eigen::Vector3d::Zero();
  bool has_c0_ = false;
  bool has_q_ = false;
  Eigen::Matrix<double, 5, 1> q_ = Eigen::Matrix<double, 5, 1>::Zero();
  int last_iterations_ = 0;
};

/// Batch use: feeds every observation; if the window ends in phase 1, forces phase 2 once.
TrajectoryEstimate nakashimaEstimate(const Observations& obs, const physics::Model& model,
                                     const NakashimaConfig& config = {});

}  // namespace estimation
}  // namespace topspin
