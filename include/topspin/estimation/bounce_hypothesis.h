/// @file Bounce hypotheses for the EKF (ours): when observations are gated near a table bounce,
/// because the filter's predicted contact or rebound is off (another table height, another
/// rebound, an incident state slightly wrong) or because it predicted no bounce at all, the
/// filter is re-run from its last state before the bounce with the contact placed at candidate
/// times t_c. Each hypothesis: fly (without events) to t_c, condition on the contact height
/// p_z(t_c) = surface + r (a pseudo-measurement of σ hypothesis_contact_sigma), apply the rebound
/// model the filter uses (rebound::applyRebound, with its saltation Jacobian), inflate the
/// covariance of v (and ω when spin is state) by the rebound model's error, and filter the
/// observations since. The hypothesis with the lowest cost (Σ NIS, the contact's included, plus
/// gate_chi2 per observation it still gates) whose newest observation and at least two after
/// the contact (all when fewer) pass the gate, with fewer gated than passing after the contact,
/// is kept; the spin goes on through the rebound. BallEkf also tries them on an observation it
/// accepted near a bounce with a high NIS (EkfConfig::hypothesis_nis, hypothesis_margin).
#pragma once

#include <vector>

#include "topspin/estimation/ekf_step.h"

namespace topspin {
namespace estimation {

/// One position observation: time [s], position [m], covariance [m²].
struct EkfObservation {
  double t = 0.0;
  Eigen::Vector3d z = Eigen::Vector3d::Zero();
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
};

/// The filter after an accepted update, with that update's NIS and the flight's bounces so far.
struct EkfSnapshot {
  EkfPoint point;
  int bounces = 0;
  double nis = 0.0;
};

struct BounceHypothesis {
  bool accepted = false;
  double t_contact = 0.0;   ///< contact time of the kept hypothesis [s]
  double cost = 0.0;        ///< its cost [-]
  int anchor = -1;          ///< index in the history of the state it started from
  int candidates = 0;       ///< hypotheses evaluated
  /// Cost of the filter's own path over the same observations (Σ NIS of its updates after the
  /// oldest anchor, gate_chi2 per observation it gated) [-]
  double baseline = 0.0;
  /// The snapshots of the updates it accepted, in time order (the last one is at the newest
  /// observation); their bounces count includes the hypothesis' bounce.
  std::vector<EkfSnapshot> snapshots;
};

/// True when the recent history puts a table contact near t_obs [s]: a descending state within
/// config.hypothesis_window before t_obs whose ballistic contact time is at most half a window
/// after t_obs (a bounce predicted, or the ball low and falling: a bounce not predicted).
bool nearBounce(const EkfModel& m, const std::vector<EkfSnapshot>& history, double t_obs);

/// Searches contact times after each of the (up to two) latest descending snapshots of
/// `history` within the window, up to the newest observation; `observations` are the recent
/// ones in time order (those up to the oldest anchor are skipped), the newest last (the one just
/// gated). Returns the best accepted hypothesis, or one with accepted = false; baseline is set
/// either way when an anchor exists.
BounceHypothesis searchBounceHypotheses(const EkfModel& m, const SpinInput& spin,
                                        const std::vector<EkfSnapshot>& history,
                                        const std::vector<EkfObservation>& observations);

/// Applies a contact at f->t: conditions on p_z = contact height, applies the rebound with its
/// saltation and the hypothesis' covariance inflation. Returns the contact's NIS, or -1 when the
/// state cannot bounce there (ascending, or off the table by more than the margin).
double applyContact(const EkfModel& m, const SpinInput& spin, EkfPoint* f);

}  // namespace estimation
}  // namespace topspin
