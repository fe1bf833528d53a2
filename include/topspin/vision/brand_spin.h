/// @file Spin from the brand track (001 section IV): per frame, the brand directions seen by
/// the cameras are fused by confidence; the spin axis is the normal of a RANSAC plane fit to
/// the directions (the brand runs on a circle of latitude about the axis); the rate is the
/// slope of the unwrapped angle about the axis (001 eq 17 is its two-point form). Re-estimated
/// every frame; restart() after a bounce. Refuses (valid = false, with the reason) when the
/// track cannot give a trustworthy spin: too few frames, the brand near the axis, a short arc,
/// an inconsistent track, a rate alias the trajectory prior cannot resolve, a spin the prior
/// contradicts.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

namespace topspin {
namespace vision {

/// One camera's brand observation in one frame.
struct BrandSample {
  Eigen::Vector3d dir = Eigen::Vector3d::UnitX();  ///< brand direction, ball frame (unit) [-]
  double confidence = 0.0;                         ///< recognition confidence [0..1]
  /// Covariance of `dir` (rank 2, in the tangent plane at dir) from the pose-error model
  /// (readingCovariance) [rad^2]; zero when not known: the estimator then takes
  /// (direction_sigma / confidence)^2 in both tangent directions.
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
};

/// One fused frame of the track.
struct BrandTrackPoint {
  double t = 0.0;            ///< exposure time [s]
  Eigen::Vector3d dir;       ///< fused unit direction, ball frame [-]
  double confidence = 0.0;   ///< summed confidence of the fused samples [-]
  /// Covariance of `dir` (the fused samples' by their weights, in the tangent plane; zero
  /// when a sample had none) [rad^2].
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
};

/// The pose-error model of one brand reading (001 eq 7-16 linearised): the brand centre's pixel
/// relative to the ball centre's has an error of `pixel_sigma` [px] per image axis (brand blob
/// centroid and ball silhouette centre together), on a ball of apparent radius `radius_px`.
/// The brand's offset from the centre over the apparent radius is sin(view) of its direction
/// `dir_cam` (optical frame, unit, from the ball centre) seen along the line of sight `los`
/// (camera -> ball, unit): an offset error e moves the direction by e / radius_px across the
/// offset and by e / (radius_px cos(view)) along it (the sphere's foreshortening), cos(view) at
/// least `min_cos`. Returns the covariance in the frame `R_out_cam` maps into (e.g. table)
/// [rad^2], rank 2 in the tangent plane at the direction.
Eigen::Matrix3d readingCovariance(const Eigen::Vector3d& dir_cam, const Eigen::Vector3d& los,
                                  double radius_px, double pixel_sigma,
                                  const Eigen::Matrix3d& R_out_cam, double min_cos = 0.1);

struct BrandSpinConfig {
  int min_frames = 3;                ///< frames with a brand before any estimate
  double min_confidence = 0.4;       ///< samples below this are ignored [-] (weighted by
                                     ///< confidence², error direction_sigma / confidence)
  double inlier_distance = 0.06;     ///< RANSAC plane distance threshold (unit sphere) [-]
  int ransac_iterations = 100;       ///< RANSAC hypotheses
  double min_inlier_fraction = 0.6;  ///< refuse below this share of inliers [-]
  double min_circle_radius = 0.15;   ///< refuse when the brand runs this close to the axis [-]
                                     ///< (the angle noise direction_sigma / radius enters the
                                     ///< alias test and the rate's covariance)
  double max_angle_residual = 0.2;   ///< refuse when the angle fit's RMS exceeds this [rad]
  double direction_sigma = 0.03;     ///< brand direction error per reading, the floor of the
                                     ///< angle noise (/ circle radius) in the alias test and
                                     ///< of the plane residual in the axis error [rad]
  double axis_sigma_floor = 0.02;    ///< added in quadrature to the axis's σ in the alias
                                     ///< test and the prior gate (a guard, not an error model) [rad]
  /// The published covariance (BrandSpinEstimate::cov): the readings' own covariances
  /// (BrandSample::cov, the pose-error model) propagated through the plane fit and the rate
  /// fit, scaled up (never down) when the fits' residuals exceed them, plus this systematic
  /// error of the axis in quadrature (pose errors shared by a track's readings: the ball
  /// centre's bias, the camera's pose) [rad]
  double axis_systematic_sigma = 0.012;
  double max_axis_sigma = 0.14;      ///< refuse when the axis's σ (short arc) exceeds this [rad]
  double max_gap = 0.1;              ///< restart when frames are further apart [s]
  double max_rate = 700.0;           ///< largest spin rate searched [rad/s]
  double prior_rate_sigma = 0.35;    ///< prior's rate σ as a share of its magnitude [-]
  double prior_rate_floor = 30.0;    ///< added in quadrature to the prior's σ [rad/s]
  double prior_cov_scale = 1.5;      ///< the prior's covariance is inflated by this² (model
                                     ///< error beyond its Gauss-Newton covariance) [-]
  /// The published trajectory fallback (fallbackSpin): the trajectory filter's spin posterior
  /// re-weighed from its own prior N(0, trajectory_prior_sigma² I) (TrajectoryPrediction's
  /// init_spin_sigma, deliberately weak: the alias test must not be pulled toward zero) to the
  /// spread of the spins met, N(0, spin_population_sigma² I) per axis [rad/s]; 0 = keep the
  /// trajectory's posterior as it is. 100 rad/s: the simulated scene's spins (config/
  /// simulator.yaml: magnitude uniform in 0-300 rad/s, any axis) have E|ω|² / 3 = 100² per axis
  double trajectory_prior_sigma = 300.0;
  double spin_population_sigma = 100.0;
  /// ... and the trajectory's information on any spin component capped at that of this σ
  /// [rad/s] (0: no cap). In the demo's first frames of a flight the trajectory filter's spin
  /// covariance is sometimes far too small along one direction (demo seed 12: NEES 59 with
  /// 197 rad/s of error), which the filter on white position noise does not show; set on the
  /// demo scene's seeds 11-13 (docs/results/brand_covariance.md)
  double trajectory_spin_floor = 70.0;
  double prior_gate = 16.3;          ///< refuse when the brand spin and the prior differ by
                                     ///< more than this Mahalanobis² (χ²₃ at 99.9 %) [-]
  double alias_margin = 9.0;         ///< refuse unless the best rate beats every alias by
                                     ///< this much in χ² (phase fit + prior) [-]
  std::uint64_t seed = 7;            ///< RANSAC sampling seed
  /// "" when usable, else a sentence naming the bad field.
  std::string validate() const;
};

/// The estimate after the frames seen so far.
struct BrandSpinEstimate {
  bool valid = false;
  Eigen::Vector3d w = Eigen::Vector3d::Zero();      ///< spin, table frame [rad/s]
  Eigen::Matrix3d cov = Eigen::Matrix3d::Identity() * 1e6;  ///< covariance [(rad/s)^2]
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();  ///< unit axis (sign: along w) [-]
  double rate = 0.0;          ///< |w| [rad/s]
  double rate_eq17 = 0.0;     ///< 001 eq (17): first-to-last unwrapped angle over time [rad/s]
  double circle_radius = 0.0; ///< radius of the brand's circle about the axis (unit sphere) [-]
  int frames = 0;             ///< fused frames in the track
  int inliers = 0;            ///< frames on the fitted plane
  double confidence = 0.0;    ///< [0..1]
  std::string reason;         ///< why not valid ("" when valid)
  /// Valid although the trajectory prior contradicted it (the brand alone is unambiguous).
  bool prior_contradicted = false;
  /// The brand's spin and covariance once a rate was fitted, also when refused for an alias or
  /// the prior (zero before that) [rad/s, (rad/s)^2]: fallbackCovariance() widens the
  /// trajectory spin by the disagreement.
  Eigen::Vector3d w_candidate = Eigen::Vector3d::Zero();
  Eigen::Matrix3d cov_candidate = Eigen::Matrix3d::Identity() * 1e6;
};

/// Fuses one frame's samples by confidence (001 Fig. 6b): the weighted mean direction.
/// Returns nullopt when no sample reaches `min_confidence` or one is not finite.
std::optional<BrandTrackPoint> fuseSamples(double t, const std::vector<BrandSample>& samples,
                                           double min_confidence);

/// Least-squares plane n.x = d through weighted points; n is the unit normal, d >= 0.
void fitPlane(const std::vector<Eigen::Vector3d>& pts, const std::vector<double>& weights,
              Eigen::Vector3d* n, double* d);

class BrandSpinEstimator {
 public:
  explicit BrandSpinEstimator(const BrandSpinConfig& config = {});
  /// Adds the samples exposed at one instant t (any number of cameras triggered together,
  /// fused by confidence; an empty list is an instant without brand). Cameras triggered at
  /// different times (a trigger phase offset) are added by separate calls, each at its own
  /// exposure time: the track then holds non-uniformly spaced points, and the rate search and
  /// the unwrapping use the real times, so an alias must fit every sampling phase.
  /// Returns false (and changes nothing) for a non-finite or non-increasing time.
  bool addFrame(double t, const std::vector<BrandSample>& samples);
  /// Spin from the track so far. The brand's angle gives the rate only up to 2π/Δt (aliasing
  /// above π/T); `prior` (e.g. the trajectory estimate) picks among the aliases. Without a
  /// prior, or when it cannot decide, an ambiguous rate is refused, not guessed.
  /// The prior is a Gaussian N(prior, prior_cov) [rad/s, (rad/s)^2] of what the trajectory
  /// data say about ω. It must not be shrunk toward zero spin (a zero-mean regulariser of
  /// 100 rad/s makes the alias nearest zero look certain): take it from a fit with a flat spin
  /// prior, whose covariance is large along the unobservable directions. Without `prior_cov`
  /// its σ is `prior_rate_sigma` |prior| + `prior_rate_floor` per axis. Each alias r n on the
  /// fitted axis n is scored by -2 ln N(r n; prior, C + r² Σ_axis), Σ_axis the axis's own error
  /// from the plane fit; the estimate is refused when an alias is not excluded by
  /// `alias_margin`, when the chosen spin and the prior differ by more than `prior_gate` (never
  /// a confident spin the trajectory contradicts), or when the arc is too short
  /// (`max_axis_sigma`).
  BrandSpinEstimate estimate(const std::optional<Eigen::Vector3d>& prior = std::nullopt,
                             const std::optional<Eigen::Matrix3d>& prior_cov = std::nullopt) const;
  /// The trajectory spin as published when the brand is refused (chooseSpin's fallback). The
  /// trajectory's spin as the estimator believes it, N(w, P') with P' = priorCovariance (its
  /// covariance × prior_cov_scale² + prior_rate_floor²), has the information
  /// Λ = P'⁻¹ - S₀⁻¹ beyond its prior S₀ = (prior_cov_scale² trajectory_prior_sigma² +
  /// prior_rate_floor²) I (eigenvalues clipped to [0, 1 / trajectory_spin_floor²], each
  /// direction's likelihood mean kept). Under the population prior S_p =
  /// spin_population_sigma² I the posterior is C = (Λ + S_p⁻¹)⁻¹ with mean C η (η the
  /// information vector): Bayes with the prior the spins are drawn from. At the start of a
  /// flight the trajectory knows little, and its weak prior's 300 rad/s per axis had overstated
  /// the error of spins of at most 300 rad/s threefold (NEES per track 0.3-1.2). Widened as
  /// fallbackCovariance() widens it when the brand's candidate contradicts it. Without
  /// spin_population_sigma: priorCovariance's w, P'.
  std::pair<Eigen::Vector3d, Eigen::Matrix3d> fallbackSpin(const BrandSpinEstimate& brand,
                                                           const Eigen::Vector3d& trajectory_w,
                                                           const Eigen::Matrix3d& trajectory_cov) const;
  /// The covariance a trajectory spin (the prior) is published with when the brand is refused:
  /// the prior's as the estimator uses it (prior_cov_scale², prior_rate_floor), widened by
  /// (w_brand - w_traj)(w_brand - w_traj)ᵀ when the brand's candidate contradicts it beyond
  /// prior_gate (the trajectory's covariance is often too small early in a flight).
  Eigen::Matrix3d fallbackCovariance(const BrandSpinEstimate& brand, const Eigen::Vector3d& trajectory_w,
                                     const Eigen::Matrix3d& trajectory_cov) const;
  /// Forgets the track (after a bounce: the spin changes).
  void restart();
  const std::vector<BrandTrackPoint>& track() const { return track_; }
  const BrandSpinConfig& config() const { return config_; }

 private:
  BrandSpinConfig config_;
  std::vector<BrandTrackPoint> track_;
  double last_t_ = -1e300;
};

/// Which spin the system reports (BallSpin.method).
enum class SpinMethod { kBrand, kTrajectory, kNone };
const char* toString(SpinMethod m);

struct SpinChoice {
  SpinMethod method = SpinMethod::kNone;
  Eigen::Vector3d w = Eigen::Vector3d::Zero();  ///< [rad/s]
  Eigen::Matrix3d cov = Eigen::Matrix3d::Identity() * 1e6;  ///< [(rad/s)^2]
  std::string note;  ///< e.g. the brand's refusal reason when falling back
};

/// The brand estimate when valid, else the trajectory estimate (when given), else none.
SpinChoice chooseSpin(const BrandSpinEstimate& brand,
                      const std::optional<Eigen::Vector3d>& trajectory_w,
                      const Eigen::Matrix3d& trajectory_cov);

}  // namespace vision
}  // namespace topspin
