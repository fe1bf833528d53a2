/// @file Extended Kalman filter of the ball's flight (001 eq 18-19, done properly): RK4-discretised
/// model and its Jacobian, process noise, per-observation covariance, Mahalanobis gating, bounce
/// detection with a state reset through the rebound model, and re-filtering of the current flight
/// when the spin estimate changes (001 section V.A). Spin is an input (measured) or state.
#pragma once

#include <deque>
#include <memory>
#include <string>

#include <Eigen/Core>

#include "topspin/physics/model.h"
#include "topspin/physics/types.h"

namespace topspin {
namespace estimation {

/// Named indices of the 9-D state [p, v, ω] (ω used only when spin is estimated as state).
enum StateIndex : int { kPx = 0, kPy, kPz, kVx, kVy, kVz, kWx, kWy, kWz, kStateSize };

using StateVector = Eigen::Matrix<double, kStateSize, 1>;
using StateCovariance = Eigen::Matrix<double, kStateSize, kStateSize>;

struct EkfConfig {
  double accel_noise = 0.5;        ///< white acceleration noise density q [m/s^2/sqrt(Hz)]
  double spin_noise = 5.0;         ///< random-walk spin noise [rad/s/sqrt(s)] (spin as state)
  double gate_chi2 = 16.27;        ///< Mahalanobis gate on the innovation (3 dof, 99.9 %)
  bool spin_as_state = false;      ///< estimate ω in the state (else it is an input)
  /// Spin input (spin_as_state false) as the prior of ω in the state rather than a fixed
  /// input: each flight starts from N(w, cov) of the latest spin (re-filtered when it
  /// changes), and the observations update ω by their gain, so an uncertain spin moves the
  /// state and the prediction only as much as its covariance allows (issue 16). No random walk.
  /// After a bounce, a spin stamped after it enters at that bounce (setSpin with a stamp): the
  /// flight before the bounce is not re-filtered with the spin after it. A flight that starts
  /// more than max_gap after the spin's stamp (an earlier shot's spin), or with no spin given,
  /// starts from the spin's mean with init_spin_sigma instead of its covariance (issue 19).
  bool spin_input_prior = false;
  /// ω is in the filter's state (estimated, or an input taken as its prior).
  bool spinInState() const { return spin_as_state || spin_input_prior; }
  double init_velocity_sigma = 5.0;  ///< prior σ of v at initialisation [m/s]
  double init_spin_sigma = 300.0;    ///< prior σ of ω at initialisation [rad/s]
  double max_gap = 0.1;            ///< restart the track after this long without data [s]
  int max_consecutive_rejections = 5;  ///< restart after this many gated observations in a row
  double bounce_velocity_sigma = 0.3;  ///< rebound-model uncertainty added to v at a bounce [m/s]
  double bounce_spin_sigma = 30.0;     ///< same for ω when spin is state [rad/s]
  /// Bounce hypotheses (estimation/bounce_hypothesis.h): when observations are gated near a
  /// bounce (predicted, or the ball low and descending), the filter re-runs from its last state
  /// before the bounce with the rebound applied at candidate contact times and keeps the best
  /// hypothesis whose innovations pass the gate, instead of restarting.
  bool bounce_hypotheses = true;
  int hypothesis_min_gated = 1;        ///< gated observations in a row before one is tested [-]
  double hypothesis_window = 0.1;      ///< how far back the state before the bounce may lie [s]
  double hypothesis_velocity_sigma = 1.0;  ///< rebound-model error under a hypothesis [m/s]
  double hypothesis_spin_sigma = 100.0;    ///< same for ω when spin is state [rad/s]
  /// σ of the contact height p_z = surface + r at a hypothesis' contact: how well the filter
  /// knows the table's height [m]
  double hypothesis_contact_sigma = 0.01;
  double hypothesis_step = 0.001;      ///< spacing of the candidate contact times [s]
  /// An observation accepted near a bounce without one, with an NIS above this (χ²₃ 99 %), also
  /// tests hypotheses: the first one after a contact earlier than predicted passes the gate on
  /// the wrong side of the table [-]
  double hypothesis_nis = 11.34;
  /// ...and a hypothesis replaces the no-bounce path when its cost is this much lower [-]
  double hypothesis_margin = 4.0;
  double hypothesis_table_margin = 0.05;  ///< contact allowed this far outside the outline [m]
};

/// What the filter did, counted since construction (re-filtering on a spin change not counted).
struct EkfCounters {
  int observations = 0;           ///< valid observations fed in
  int gated = 0;                  ///< observations gated (not used)
  int bounces_predicted = 0;      ///< bounces applied by the time update and accepted
  /// Hypotheses accepted: bounces kept by one instead of a restart (a bounce's hypothesis may
  /// be replaced by a better one a frame later, each counted)
  int bounces_by_hypothesis = 0;
  int hypothesis_searches = 0;    ///< hypothesis searches run (accepted or not)
  int restarts_gap = 0;           ///< restarts after max_gap without data
  int restarts_rejected = 0;      ///< restarts after max_consecutive_rejections gated in a row
};

/// Result of one observation update.
/// kHypothesis: the observation was gated by the filter's own prediction but a bounce hypothesis
/// explains it and the observations gated before it; the filter now holds that hypothesis.
enum class UpdateResult {
  kInitialized,
  kAccepted,
  kGated,
  kBounce,
  kRestarted,
  kInvalid,
  kHypothesis
};
const char* toString(UpdateResult r);

class BallEkf {
 public:
  BallEkf(const physics::Model& model, const EkfConfig& config);

  /// Feeds a position observation at time t [s] with covariance R [m^2] (table frame).
  /// Non-finite input or t not after the last update gives kInvalid and changes nothing.
  UpdateResult addObservation(double t, const Eigen::Vector3d& z, const Eigen::Matrix3d& R);
  /// Sets the spin input (measured spin) and re-filters the current flight with it.
  void setSpin(const Eigen::Vector3d& w, const Eigen::Matrix3d& cov);
  /// The same for a spin measured at t [s]. With spin_input_prior, once the flight bounced, a
  /// spin stamped after the last bounce is a measurement of ω at that bounce (the filter when
  /// it took it, before any spin of that part of the flight) and only the flight after it is
  /// re-filtered; one stamped before it is too late for this flight (kept as the next one's
  /// prior). Before any bounce (and without spin_input_prior) as setSpin(w, cov).
  void setSpin(const Eigen::Vector3d& w, const Eigen::Matrix3d& cov, double t);

  bool initialized() const;
  /// Filtered state and its 9x9 covariance at the last update time.
  physics::BallState state() const;
  StateCovariance covariance() const;
  /// Id of the current flight (incremented at each restart, not at bounces).
  int trajectoryId() const;
  /// Number of bounces seen in the current flight.
  int bounces() const;
  /// Normalised innovation squared of the last accepted update (NIS).
  double lastNis() const;
  /// Counters since construction.
  const EkfCounters& counters() const;
  void reset();

 private:
  struct Impl;
  std::shared_ptr<Impl> impl_;
};

}  // namespace estimation
}  // namespace topspin
