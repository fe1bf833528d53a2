/// @file What the protocols of `topspin bench accuracy` share: the methods compared, their
/// settings, the simulated measurement and the online per-frame estimators of one trajectory.
#pragma once

#include <random>
#include <vector>

#include <Eigen/Core>

#include "topspin/estimation/ekf.h"
#include "topspin/estimation/estimate.h"
#include "topspin/estimation/nakashima.h"
#include "topspin/estimation/predictor.h"
#include "topspin/estimation/spin_evidence.h"
#include "topspin/estimation/trajectory_fit.h"
#include "topspin/physics/propagator.h"
#include "topspin/sim/scene.h"

namespace topspin {
namespace eval {
namespace accuracy {

enum MethodId { kNoSpin, kChen, kNakashima, kOurs, kOursTrueSpin, kEkfTrueSpin, kMethods };
extern const char* const kMethodNames[kMethods];

/// The NEES of our spin estimate against the true spin, (ω̂ - ω)ᵀ P_ω⁻¹ (ω̂ - ω), summed over
/// every estimate of a protocol (χ²(3) per estimate when the estimate is consistent).
struct SpinNees {
  double sum = 0.0;
  /// The same on the two components ⊥ the estimated velocity (those a flight sees; χ²(2)).
  double sum_seen = 0.0;
  size_t estimates = 0;
  std::vector<double> values;  ///< every estimate's NEES (3 components)
  /// ωᵀ Σ_p⁺ ω of the true spins against the protocol's population (what the zero estimate
  /// with the population's covariance would score): a world sample whose spins are smaller or
  /// larger than its population's moments moves every estimator's NEES with it.
  double sum_truth = 0.0;
  size_t shots = 0;  ///< trajectories that gave at least one estimate
  estimation::SpinRule rule = estimation::SpinRule::kHard;  ///< set by the bench for its line
  double mean() const { return estimates ? sum / static_cast<double>(estimates) : 0.0; }
  /// The median, and the fraction of estimates at or below χ²(3, 0.95) = 7.81.
  double median() const;
  double fractionWithin95() const;
  double meanTruth() const {
    return estimates ? sum_truth / static_cast<double>(estimates) : 0.0;
  }
  double meanSeen() const {
    return estimates ? sum_seen / static_cast<double>(estimates) : 0.0;
  }
};

/// The two-sided 95 % bounds of the mean of `samples` independent χ²(dof) values
/// (Wilson-Hilferty: χ²ₖ(p) ≈ k (1 - 2/(9k) + z_p √(2/(9k)))³), each divided by samples.
void chiSquareMeanBounds(int dof, size_t samples, double* lo, double* hi);

/// Settings shared by the protocols (command-line options).
struct Settings {
  double spin_prior_sigma = 0.0;  ///< our estimator's prior σ of ω [rad/s] (0: its default)
  double ekf_accel_noise = 0.05;  ///< EKF acceleration noise [m/s²/√Hz] (no process noise here)
  bool spin_evidence = true;      ///< ours: the spin only where the window supports it
  estimation::SpinRule spin_rule = estimation::SpinRule::kHard;  ///< ours: how (spin_evidence.h)
  SpinNees* nees = nullptr;       ///< when set, our spin estimates' NEES are added to it
  /// ours: the covariance is reported against the protocol's spin population (the world's;
  /// trajectory_fit.h spin_population), else against the estimator's prior.
  bool world_population = true;
  bool population_given = false;  ///< set by each protocol: spin_population is its world's
  Eigen::Matrix3d spin_population = Eigen::Matrix3d::Zero();  ///< [(rad/s)^2]
};

/// The covariance of spins of magnitude uniform in [lo, hi] about uniformly random axes:
/// E|ω|²/3 per component, E|ω|² = (hi³ - lo³) / (3 (hi - lo)) [(rad/s)^2].
Eigen::Matrix3d randomAxisPopulation(double lo, double hi);

/// The spin population of a protocol's world as it is flown: the second moments E[ω ωᵀ] of
/// `shots` shots of `config` drawn with another seed (`seed`, not the protocol's), kept as the
/// protocol keeps them (a hitting-plane crossing; and a bounce when `need_bounce`). The
/// generator keeps only valid rallies, which drops more of the large spins than the nominal
/// randomAxisPopulation says [(rad/s)^2].
Eigen::Matrix3d flownPopulation(sim::ShotConfig config, const physics::Model& model, int shots,
                                std::uint64_t seed, bool need_bounce);

/// Measures a flown shot at `rate` [Hz] with Gaussian noise `sigma` [m] per axis up to `t_end`
/// [s] (no drops, no outliers).
estimation::Observations measureShot(const sim::ShotTruth& truth, const physics::Model& model,
                                     double rate, double sigma, std::mt19937_64& rng,
                                     double t_end);

/// The prediction from state s (hitting plane x = -1.37; `to_table_height`: no hitting plane,
/// so the first crossing of the table's contact height is found on or off the table).
estimation::Prediction predictFrom(const physics::Model& model, const physics::BallState& s,
                                   bool to_table_height = false);

/// Online per-frame estimators of one trajectory.
struct Online {
  const physics::Model& model;
  Eigen::Vector3d true_spin;
  double sigma;
  estimation::SpinEvidenceFitter ours;  ///< spin estimated (the test off: the free fit alone)
  estimation::TrajectoryFitter ours_true_spin, nospin;
  estimation::NakashimaEstimator nakashima;
  estimation::BallEkf ekf;
  estimation::Observations obs;
  SpinNees* nees = nullptr;
  bool counted = false;  ///< this trajectory is counted in nees->shots
  Eigen::Matrix3d population_pinv = Eigen::Matrix3d::Zero();  ///< Σ_p⁺ (0: no population)
  /// The shot's events (bounces change the true spin); when empty the spin is true_spin
  /// throughout (the simulated flights have no spin decay).
  std::vector<physics::Event> events;

  Online(const physics::Model& m, const Eigen::Vector3d& w, double s, const Settings& settings);
  void add(double t, const Eigen::Vector3d& p);
  /// The estimate of method m from the frames so far.
  estimation::TrajectoryEstimate estimate(int m);
};

}  // namespace accuracy
}  // namespace eval
}  // namespace topspin
