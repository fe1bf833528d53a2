/// @file Online learning of the rebound coefficients from observed bounces: linear least squares
/// of 001 eq (20) (b1..b6), Chen's linear baseline (000 eq (36)-(37)), or restitution e and
/// friction μ of the friction models (000 eq (13), (22)-(28)) by Ceres.
#pragma once

#include <deque>
#include <string>

#include "topspin/rebound/bounce_detector.h"
#include "topspin/rebound/rebound_model.h"

namespace topspin {
namespace rebound {

struct LearnerConfig {
  int min_samples = 3;     ///< bounces needed before a fit replaces the prior [-]
  int max_samples = 200;   ///< sliding window of the most recent bounces [-]
  bool fit_spin_rows = false;  ///< also fit b4, b5, b6 (needs measured emergent spin)
  double prior_weight = 1e-3;  ///< ridge weight pulling degenerate directions to the prior [-]
};

/// "" when fine, else a sentence naming the bad field.
std::string validate(const LearnerConfig& config);

/// Result of a fit. `params` equals the prior until `learnt`.
struct ReboundFit {
  ReboundParams params;
  int samples = 0;            ///< bounces used [-]
  double rms_residual = 0.0;  ///< RMS of v_out - model(v_in, w_in) over the samples [m/s]
  bool learnt = false;
};

class ReboundLearner {
 public:
  /// `prior` fixes the model kind and the values kept until enough bounces are seen.
  ReboundLearner(const ReboundParams& prior, const LearnerConfig& config);
  /// Adds a bounce; non-finite or upward incident (v_in.z >= 0) samples are refused (false).
  bool add(const BounceSample& sample);
  /// Fits the coefficients to the current window (the prior until min_samples).
  ReboundFit fit() const;
  size_t size() const { return samples_.size(); }
  void clear() { samples_.clear(); }

 private:
  ReboundParams fitLinearZhang() const;
  ReboundParams fitLinearChen() const;
  ReboundParams fitFriction() const;
  ReboundParams prior_;
  LearnerConfig config_;
  std::deque<BounceSample> samples_;
};

/// RMS of the emergent-velocity residual of `params` over `samples` [m/s].
double reboundRms(const ReboundParams& params, const std::deque<BounceSample>& samples);

}  // namespace rebound
}  // namespace topspin
