/// @file 001's spin vision in simulation: two pan-tilt long-lens heads, one on each side of the
/// table, film a flying, spinning ball; each frame is rendered, the ball located, the brand
/// recognised, its pose restored in ball coordinates (with the ball position from the position
/// vision system, noisy) and the spin re-estimated. Used by the tests and `topspin bench spin`.
#pragma once

#include <optional>
#include <random>
#include <string>
#include <vector>

#include "topspin/physics/types.h"
#include "topspin/sim/brand_render.h"
#include "topspin/vision/brand_recognition.h"
#include "topspin/vision/brand_spin.h"
#include "topspin/pantilt/pan_tilt.h"

namespace topspin {
namespace sim {

struct BrandSceneConfig {
  BrandRenderConfig render;
  /// Head bases in the table frame; default: the pipeline's (pantilt::defaultPanTiltLayout,
  /// config/pan_tilt_heads.yaml), one head on each side of the table, raised and diagonal, at
  /// (-1.3, -2.2, 1.0) and (1.3, 2.2, 1.0) m, facing the table centre.
  std::vector<pantilt::PanTiltKinematics> heads = defaultHeads();
  double rate_hz = 120.0;             ///< pan-tilt camera rate [Hz]
  /// Hardware-trigger phase of each head as a share of the frame period, in [0, 1) [-]: head h
  /// exposes at t_i + trigger_offset[h] / rate_hz. Default: head 0 at 0, head 1 half a frame
  /// later, so the brand is read at two interleaved phases and a rate alias must fit both
  /// (2π/T = 754 rad/s becomes 4π/T = 1508 rad/s at 120 fps). Missing entries are 0; all 0
  /// gives the simultaneous triggers (readings at one instant fused by confidence).
  std::vector<double> trigger_offset = {0.0, 0.5};
  /// Every head's frame i is exposed trigger_jitter[i mod size] frame periods earlier: head h
  /// at t_i + (trigger_offset[h] - jitter) / rate_hz (an unstaggered head's jittered frame lies
  /// between frames i - 1 and i, as the simulator's heads can expose it without the future:
  /// sim::PanTiltRig). Non-uniform frame spacing, same mean rate. Default {0, 0.1}: spacings 0.9 T and 1.1 T
  /// (the camera must run at 1 / 0.9 T = 133 fps at peak, 120 fps on average). A rate alias
  /// must then fit both spacings: r' - r = 2π m / 1.1T = 2π m' / 0.9T has its smallest
  /// solution at 10 · 2π / T, beyond any spin, so even one head alone pins the rate (with
  /// uniform frames one head leaves aliases 2π/T = 754 rad/s apart, which a weak trajectory
  /// prior cannot tell apart). Empty: uniform. Entries in [0, 1), not above a staggered head's
  /// offset.
  std::vector<double> trigger_jitter = {0.0, 0.1};
  double position_noise = 0.009;      ///< position vision error per axis [m] (001: < 0.9 cm)
  double tracking_noise_px = 3.0;     ///< ball offset from the image centre (tracking) [px]
  vision::BrandRecognitionConfig recognition;
  vision::BrandSpinConfig spin;
  static std::vector<pantilt::PanTiltKinematics> defaultHeads();
  /// Head h's exposure in frame `frame` after the frame's time [s]: its trigger offset less
  /// the frame's jitter (negative: before the frame time).
  double triggerDelay(size_t h, size_t frame = 0) const;
  /// "" when usable, else a sentence naming the bad field.
  std::string validate() const;
};

/// One frame of the scene.
struct BrandFrame {
  double t = 0.0;                       ///< [s]
  int brand_detections = 0;             ///< cameras that read the brand
  vision::BrandSpinEstimate estimate;   ///< after this frame
  std::vector<std::string> notes;       ///< per camera: "brand read" or why not
  std::vector<vision::BrandSample> samples;  ///< the brand directions read this frame
  std::vector<double> sample_t;         ///< each sample's exposure time (its head's trigger) [s]
  std::vector<int> sample_head;         ///< each sample's head (index into the heads)
  std::vector<Eigen::Vector3d> sample_truth;  ///< true brand direction at each sample's time [-]
  Eigen::Vector3d brand_truth;          ///< true brand direction at t, ball frame [-]
  /// Per head: cosine between the true brand centre's direction and the line of sight to the
  /// head's camera at its exposure (< 0: the brand centre on the far hemisphere); NaN when the
  /// head filmed nothing (no truth between triggers) [-].
  std::vector<double> head_cos_view;
  bool restarted = false;               ///< the track restarted here (a bounce before it)
};

/// Films the ball states `truth` (one per frame, spaced 1/rate_hz, ω constant between them)
/// from initial orientation `q0`, re-estimating the spin every frame. A head with a trigger
/// offset films the ball between frames i and i + 1 (cubic Hermite in p, v; orientation turned
/// by ω_i), after the last frame by extrapolation with the last interval's acceleration; it
/// reads nothing in an interval with a bounce ("no truth between triggers (bounce)"). Each
/// reading enters the estimator at its own exposure time; readings at one instant are fused. `prior` is passed to the
/// estimator (the trajectory estimate), may be nullopt. The track restarts after a bounce
/// (v_z turning from down to up between two frames), as the pipeline does on the bounce
/// count of its state estimate.
std::vector<BrandFrame> filmBrandSpin(const BrandSceneConfig& config,
                                      const std::vector<physics::BallState>& truth,
                                      const Eigen::Quaterniond& q0,
                                      const std::optional<Eigen::Vector3d>& prior,
                                      std::mt19937_64& rng);

/// The estimate after frame `k` (0-based) of `frames` (every head's reading of that frame,
/// each at its own time), re-run from their samples with another
/// prior and its covariance (see BrandSpinEstimator::estimate), honouring the restarts.
vision::BrandSpinEstimate reestimate(const vision::BrandSpinConfig& config,
                                     const std::vector<BrandFrame>& frames, size_t k,
                                     const std::optional<Eigen::Vector3d>& prior,
                                     const std::optional<Eigen::Matrix3d>& prior_cov);

/// The heads' trigger phases and frame jitter (BrandSceneConfig, PanTiltRigConfig): "" or a
/// sentence naming the bad field (an offset outside [0, 1), more offsets than heads, a jitter
/// outside [0, 1) or above a staggered head's offset) [frame periods].
std::string validateTriggers(const std::vector<double>& offset,
                             const std::vector<double>& jitter, size_t heads);

/// The ball dt [s] after `a` (0 <= dt <= b.t - a.t) between two true states: cubic Hermite in
/// p, v, ω held at a's (a staggered camera's exposure between two frames); nullopt across a
/// bounce (v_z turning from down to up) or when b is not after a.
std::optional<physics::BallState> stateBetween(const physics::BallState& a,
                                               const physics::BallState& b, double dt);

/// Angle between two spin axes [deg] and relative rate error [%] of an estimate.
double axisErrorDeg(const Eigen::Vector3d& w_est, const Eigen::Vector3d& w_true);
double rateErrorPct(const Eigen::Vector3d& w_est, const Eigen::Vector3d& w_true);

}  // namespace sim
}  // namespace topspin
