/// @file Online learning of the rebound coefficients from observed bounces: linear least squares
/// of 001 eq (20) (b1..b6), Chen's linear baseline (000 eq (36)-(37)), or restitution e and
/// friction μ of the friction models (000 eq (13), (22)-(28)) by Ceres.
///
/// Gated (issue 20 item 6: a stream of implausible bounces drove e to its 1.2 clamp and μ to 0,
/// and the pipeline used them): a bounce with an impossible apparent restitution or speed is
/// refused; a bounce whose emergent-velocity residual fails a chi-square test against the fit
/// of the others is left out of the fit; the fit is "learnt" only with min_samples consistent
/// bounces and e, μ strictly inside the physical bounds below (well inside the solver's clamp);
/// otherwise the prior is kept, and `note` says why.
#pragma once

#include <deque>
#include <string>

#include "topspin/estimation/bounce_detector.h"
#include "topspin/physics/rebound_law.h"

namespace topspin {
namespace rebound {

struct LearnerConfig {
  int min_samples = 3;     ///< bounces needed before a fit replaces the prior [-]
  int max_samples = 200;   ///< sliding window of the most recent bounces [-]
  bool fit_spin_rows = false;  ///< also fit b4, b5, b6 (needs measured emergent spin)
  double prior_weight = 1e-3;  ///< ridge weight pulling degenerate directions to the prior [-]
  double residual_sigma = 0.15;  ///< σ per axis of a consistent bounce's v_out residual [m/s]
  double residual_gate_chi2 = 16.27;  ///< chi-square gate (3 dof, 99.9 %) on that residual [-]
};

/// Physical bounds of a learnt coefficient (a table-tennis ball on a table: e ~0.75-0.95,
/// μ ~0.1-0.4). A learnt value must lie strictly inside, by kBoundMargin; the solver's clamp
/// (e in [0.05, 1.2], μ in [0, 2]) is far outside, so a fit pushed to the clamp is never learnt.
constexpr double kRestitutionMin = 0.5, kRestitutionMax = 1.0;
constexpr double kFrictionMin = 0.02, kFrictionMax = 1.0;
constexpr double kBoundMargin = 1e-3;
/// A single bounce's apparent restitution -v_out.z / v_in.z outside this is impossible or
/// implausible (energy gained; a dead ball) and the bounce is refused [-].
constexpr double kApparentRestitutionMin = 0.4, kApparentRestitutionMax = 1.05;
/// Incident or emergent speed above this is not a table-tennis bounce [m/s].
constexpr double kMaxBounceSpeed = 40.0;

/// "" when fine, else a sentence naming the bad field.
std::string validate(const LearnerConfig& config);

/// Result of a fit. `params` equals the prior until `learnt`.
struct ReboundFit {
  ReboundParams params;
  int samples = 0;            ///< bounces used [-]
  double rms_residual = 0.0;  ///< RMS of v_out - model(v_in, w_in) over the samples [m/s]
  bool learnt = false;
  int rejected = 0;           ///< bounces refused or left out since start [-]
  std::string note;           ///< why bounces were rejected / the fit was not learnt ("" if none)
};

class ReboundLearner {
 public:
  /// `prior` fixes the model kind and the values kept until enough bounces are seen.
  ReboundLearner(const ReboundParams& prior, const LearnerConfig& config);
  /// Adds a bounce; non-finite, upward incident (v_in.z >= 0), impossible-restitution or
  /// too-fast samples are refused (false) and counted (fit().rejected, fit().note).
  bool add(const BounceSample& sample);
  /// Fits the coefficients to the current window (the prior until min_samples).
  ReboundFit fit() const;
  size_t size() const { return samples_.size(); }
  void clear() { samples_.clear(); }

 private:
  using Samples = std::deque<BounceSample>;
  ReboundParams fitOn(const Samples& samples) const;
  ReboundParams fitLinearZhang(const Samples& samples) const;
  ReboundParams fitLinearChen(const Samples& samples) const;
  ReboundParams fitFriction(const Samples& samples) const;
  /// Chi-square of a sample's v_out residual under `params` (3 dof).
  double chi2(const ReboundParams& params, const BounceSample& s) const;
  /// "" when the coefficients are strictly inside the physical bounds, else why not.
  static std::string outsideBounds(const ReboundParams& p);
  ReboundParams prior_;
  LearnerConfig config_;
  Samples samples_;
  int refused_restitution_ = 0, refused_speed_ = 0, refused_other_ = 0;
};

/// RMS of the emergent-velocity residual of `params` over `samples` [m/s].
double reboundRms(const ReboundParams& params, const std::deque<BounceSample>& samples);

}  // namespace rebound
}  // namespace topspin
