/// @file Scores recorded predictions against what a recording shows later (issue 8,
/// `topspin bench playback`): each prediction's arc against the observations that came after
/// its start stamp in the same flight (position error against horizon), and its first
/// bounce against the measured bounce of that flight (bounce-point error against lead time).
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

#include "topspin/io/trajectory_csv.h"
#include "topspin/physics/model.h"
#include "topspin/tune/segment.h"

namespace topspin {
namespace eval {

/// One prediction as recorded (table frame, absolute times).
struct RecordedPrediction {
  double t_start = 0.0;                  ///< stamp of the observation it starts from [s]
  std::vector<double> times;             ///< arc sample times, increasing [s]
  std::vector<Eigen::Vector3d> positions;  ///< arc sample positions [m]
  bool has_bounce = false;
  double t_bounce = 0.0;                         ///< predicted contact time [s]
  Eigen::Vector3d bounce_p = Eigen::Vector3d::Zero();  ///< predicted contact position [m]
};

/// Scoring settings.
struct PlaybackScoreOptions {
  /// Horizon bins [s]: bin i holds horizons in (edges[i], edges[i+1]].
  std::vector<double> bin_edges = {0.0, 0.05, 0.1, 0.15, 0.2, 0.3, 0.4};
  tune::SegmentOptions segment;  ///< how the observations are cut into flights
  /// A measured bounce further than this from the predicted one in time is another event,
  /// not scored [s].
  double bounce_match_dt = 0.1;
  /// Predictions made from fewer observations of their flight than this are not scored
  /// (the first few are the estimator's start-up, not the model) [-].
  int min_observed = 0;
};

/// Errors of one horizon bin.
struct HorizonBin {
  double lo = 0.0, hi = 0.0;  ///< horizon range (lo, hi] [s]
  std::vector<double> position_errors;  ///< |p_observed - p_predicted| [m]
  /// Horizontal distance of predicted and measured first bounce, for predictions made with
  /// lead (measured bounce time - start stamp) in this bin [m].
  std::vector<double> bounce_errors;
};

/// The scores of a recording.
struct PlaybackScore {
  int observations = 0;   ///< observations read [-]
  int flights = 0;        ///< flights the observations were cut into [-]
  int measured_bounces = 0;  ///< flights with a measured bounce [-]
  int predictions = 0;    ///< predictions read [-]
  int scored = 0;         ///< predictions inside a flight with at least one later observation
  int too_early = 0;      ///< predictions skipped for options.min_observed [-]
  std::vector<HorizonBin> bins;
  std::vector<double> bounce_errors;  ///< all bounce errors (every lead > 0) [m]
  /// Fixed-width table: horizon bin, position median / p90 / n, bounce median / p90 / n [mm].
  std::string table() const;
  /// JSON with the same figures (metres; null where a bin is empty).
  std::string toJson() const;
};

/// Least-squares quadratic c0 + c1 s + c2 s^2 (s = t - t0 [s]) through the values v[a, b)
/// sampled at t[a, b); needs b - a >= 3.
Eigen::Vector3d fitQuadratic(const std::vector<double>& t, const std::vector<double>& v, size_t a,
                             size_t b, double t0);

/// The measured first bounce of a flight: the time where the quadratics z(t) fitted to the
/// samples before and after the lowest sample meet, x and y from the pre-bounce quadratics at
/// that time. False when the flight shows no bounce (tune/segment.h findBounce) or too few samples
/// on either side.
bool measuredBounce(const std::vector<double>& t, const std::vector<Eigen::Vector3d>& p,
                    double radius, double* t_bounce, Eigen::Vector3d* p_bounce);

/// Position on a recorded arc at time t by linear interpolation (the predicted bounce is
/// inserted as a node so the kink is not cut); false outside the arc's time span.
bool arcPosition(const RecordedPrediction& pred, double t, Eigen::Vector3d* p);

/// Scores every prediction: observations in the prediction's flight with stamps in
/// (t_start, t_start + last bin edge] against the arc; the bounce against the flight's measured
/// bounce when it is after t_start.
PlaybackScore scorePlayback(const io::Trajectory& observations,
                            const std::vector<RecordedPrediction>& predictions,
                            const physics::Model& model, const PlaybackScoreOptions& options = {});

}  // namespace eval
}  // namespace topspin
