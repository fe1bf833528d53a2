/// @file Scores a live prediction stream against the simulator's ground truth: bounce-point and
/// hit-point error at a decision time before each event, spin error, and observation ->
/// prediction latency; the demo's summary table and JSON (docs/design/contracts.md section 6,
/// contract keys).
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace topspin {
namespace eval {

/// Ground truth of one shot (absolute times) [SI].
struct TruthRecord {
  std::string id;
  double t_launch = 0.0, t_end = 0.0;  ///< first and last observed instant [s]
  bool has_bounce = false;
  double t_bounce = 0.0;
  Eigen::Vector3d bounce_p = Eigen::Vector3d::Zero();  ///< [m]
  bool has_hit = false;
  double t_hit = 0.0;
  Eigen::Vector3d hit_p = Eigen::Vector3d::Zero();  ///< [m]
  Eigen::Vector3d spin = Eigen::Vector3d::Zero();   ///< [rad/s]
};

/// One received prediction.
struct ScoredPrediction {
  double t_start = 0.0;     ///< stamp of the observation it starts from [s]
  double t_received = 0.0;  ///< when it arrived [s] (latency = t_received - t_start)
  bool has_bounce = false;
  Eigen::Vector3d bounce_p = Eigen::Vector3d::Zero();
  bool has_hit = false;
  Eigen::Vector3d hit_p = Eigen::Vector3d::Zero();
  bool spin_valid = false;
  Eigen::Vector3d spin = Eigen::Vector3d::Zero();  ///< spin of the start state [rad/s]
  int trajectory_id = -1;  ///< the filter's flight id of the start state (-1: unknown)
};

struct ScoringConfig {
  double bounce_lead = 0.1;  ///< bounce error of the last prediction made this long before it [s]
  double hit_lead = 0.1;     ///< hit error of the last prediction made this long before it [s]
  double min_spin_for_axis = 50.0;  ///< spin axis error only above this true spin [rad/s]
  /// Hit error after the bounce: of the first prediction made at least this long after it [s].
  double after_bounce = 0.035;
  /// Spin messages of one method further apart than this start a new track (spin_track_nees) [s].
  double track_gap = 0.1;
};

struct ScoreSummary {
  int shots = 0;            ///< shots with ground truth
  int shots_predicted = 0;  ///< shots with at least one prediction
  int shots_tracked = 0;    ///< shots with both a bounce and a hit error
  int predictions = 0;
  std::vector<double> bounce_errors, hit_errors;  ///< [m]
  /// After the bounce: hit error of the first prediction made config.after_bounce or more after
  /// the contact [m], and the time from the contact to the first prediction after it [s].
  std::vector<double> hit_errors_after_bounce, prediction_gaps_after_bounce;
  /// Flights the filter restarted within a shot (new trajectory ids in its predictions) [-].
  int filter_restarts = 0;
  std::vector<double> latencies;                  ///< [s]
  bool latency_from_images = false;  ///< latencies are images published -> prediction (wall)
  /// Image mode: the bare thread wake-ups the simulator's probe measured between frames
  /// (io::WakeProbe) [s]: the platform's cost of one hand-over, beside the pipeline's.
  std::vector<double> wake_latencies;
  std::vector<double> spin_rate_pct, spin_axis_deg;
  /// Brand mode: the pan-tilt trackers' measured ball-to-image-centre distance on the frames
  /// they servo on the ball once locked on [px]; spin messages received and how many came
  /// from the brand.
  std::vector<double> tracking_errors_px;
  int spin_messages = 0, spin_brand_messages = 0;
  /// Brand mode: the trackers' cycles that saw the ball (servoing on it) and, of those, the
  /// ones locked on it (within the lock radius once acquired); their ratio is the lock share.
  int tracking_seen_frames = 0, tracking_locked_frames = 0;
  /// tracking_locked_frames / tracking_seen_frames; NaN when no cycle saw the ball.
  double trackingLockShare() const;
  /// NEES (e^T C^-1 e, e = estimate - truth) of every spin estimate scored against the true
  /// spin at its stamp (addSpinEstimate) [-]: a 3-D spin with an honest covariance has mean 3.
  /// Successive messages of one track share their readings: these are not independent samples.
  std::vector<double> spin_nees;
  /// The independent samples: one NEES per spin track, the track's last scored message (its
  /// final estimate, from all its data) [-]. A track is the run of one method's messages
  /// (brand; trajectory fallback) within one flight segment of one shot (launch to bounce,
  /// bounce to end) and one filter flight id, split where two messages are more than
  /// track_gap apart (the brand estimator restarts its track after max_gap = 0.1 s).
  /// spin_track_nees_brand / _trajectory: the same split by method.
  std::vector<double> spin_track_nees, spin_track_nees_brand, spin_track_nees_trajectory;
  /// The two-sided 95 % interval of the mean of spin_track_nees.size() independent χ²(3)
  /// samples (NaN without samples) [-].
  double spinTrackNeesLo95() const;
  double spinTrackNeesHi95() const;
  /// Triangulated observation minus the simulator's true centre at the same stamp [m]
  /// (3-D distance); empty when no triangulated observation was scored (default mode).
  std::vector<double> triangulation_errors;
  /// Root mean square of triangulation_errors [m]; NaN when empty.
  double triangulationRmse() const;
  ScoringConfig config;
  /// Latest learnt rebound coefficients (ReboundModel), when any were received.
  bool has_rebound = false;
  std::string rebound_model;
  double rebound_restitution = 0.0, rebound_friction = 0.0;  ///< e, μ [-]
  int rebound_samples = 0;                                   ///< bounces used [-]
  /// The contract JSON (null where not measured) plus p90s and counts.
  std::string toJson() const;
  /// A human-readable table.
  std::string table() const;
};

/// q-quantile (0..1) with linear interpolation; NaN for an empty sample.
double quantile(std::vector<double> values, double q);

class PredictionScorer {
 public:
  explicit PredictionScorer(const ScoringConfig& config = {});
  void addTruth(const TruthRecord& truth);
  /// Attributed to the shot whose [t_launch, t_end] holds t_start; others are ignored (false).
  bool addPrediction(const ScoredPrediction& p);
  /// Image mode: the pipeline's per-frame processing time measured in wall time (images
  /// published -> prediction received) [s]. When any is given these are the summary's
  /// latencies (under simulated time, receive stamp - observation stamp means nothing).
  void addPipelineLatency(double seconds);
  /// One thread wake-up measured by the simulator's probe [s] (wake_latencies).
  void addWakeLatency(double seconds);
  /// The true ball centre at a frame and a triangulated observation [m], each keyed by its
  /// stamp as an integer (the caller's unit, e.g. [us]); each pair with equal keys gives one
  /// triangulation error, in either order.
  void addTruePosition(std::int64_t stamp_key, const Eigen::Vector3d& p);
  void addObservation(std::int64_t stamp_key, const Eigen::Vector3d& p);
  /// Records the latest rebound coefficients learnt online.
  void setRebound(const std::string& model, double restitution, double friction, int samples);
  /// Brand mode: one tracker frame's tracking error [px]; one spin message (brand or not).
  void addTrackingError(double px);
  void addSpinMessage(bool brand);
  /// Brand mode: one tracker cycle that saw the ball, locked on it or not.
  void addTrackingFrame(bool locked);
  /// The true spin at a simulator frame, frames in time order [s, rad/s], and a spin estimate
  /// (BallSpin) with its covariance [s, rad/s, (rad/s)^2], in any order between the two
  /// streams. Each estimate is scored by its NEES against the truth interpolated between the
  /// two frames around its stamp (of the last 2000), once both arrived; none across a bounce (the truth's spin jumps between those frames), none
  /// with a non-finite or non-positive-definite covariance.
  void addTrueSpin(double t, const Eigen::Vector3d& w);
  /// `method`: the BallSpin method (0 brand, 1 trajectory, 2 given; -1 unknown) and
  /// `trajectory_id` its flight id, which with the shot's segment define its track.
  void addSpinEstimate(double t, const Eigen::Vector3d& w, const Eigen::Matrix3d& cov,
                       int method = -1, int trajectory_id = -1);
  ScoreSummary summary() const;

 private:
  ScoreSummary rebound_;
  struct Shot {
    TruthRecord truth;
    int predictions = 0;
    bool bounce_set = false, hit_set = false, after_set = false;
    ScoredPrediction bounce_decision, hit_decision, after_decision;
    double first_after = -1.0;  ///< t_start of the first prediction after the bounce [s]
    std::vector<int> ids;       ///< flight ids seen in its predictions
  };
  ScoringConfig config_;
  std::vector<Shot> shots_;
  std::vector<double> latencies_, pipeline_latencies_, wake_latencies_, triangulation_errors_, tracking_px_;
  int spin_messages_ = 0, spin_brand_ = 0;
  int tracking_seen_ = 0, tracking_locked_ = 0;
  struct SpinSample {
    double t = 0.0;
    Eigen::Vector3d w = Eigen::Vector3d::Zero();
    Eigen::Matrix3d cov = Eigen::Matrix3d::Identity();
    int method = -1, trajectory_id = -1;
  };
  /// One scored estimate: its stamp, NEES, method and flight id (grouped into tracks).
  struct ScoredSpin {
    double t = 0.0, nees = 0.0;
    int method = -1, trajectory_id = -1;
  };
  std::vector<ScoredSpin> scored_spin_;
  /// spin_track_nees* from scored_spin_ and the shots' segments.
  void trackNees(ScoreSummary* out) const;
  void scoreSpin(const SpinSample& e, const Eigen::Vector3d& w_true);
  /// The true spin at t, interpolated between the frames around it; false outside them or
  /// across a bounce.
  bool trueSpinAt(double t, Eigen::Vector3d* w) const;
  std::map<double, Eigen::Vector3d> true_spin_;  ///< recent true spins by time (bounded)
  std::vector<SpinSample> pending_spin_;         ///< estimates newer than the latest truth
  std::vector<double> spin_nees_;
  /// Unmatched true positions and observations by stamp key (bounded, oldest dropped).
  std::map<std::int64_t, Eigen::Vector3d> true_p_, observed_p_;
  int predictions_ = 0;
};

}  // namespace eval
}  // namespace topspin
