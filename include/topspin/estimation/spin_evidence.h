/// @file Spin only as far as the window supports it (issue 14 part 4): our fit run twice on the
/// same window, once with ω free under its prior (MAP, trajectory_fit.h, model M₁) and once with
/// ω held at zero (M₀; or at the prior mean, null_at_zero). With the residual noise estimated
/// from the window itself,
///   σ̂² = SS_free / (3n - 9),   Λ = (SS_fixed - SS_free) / σ̂²  (χ²(2) under M₀: a flight sees
///   two spin components; the one along the velocity only through a bounce, and the prior holds
///   it).
/// The rules:
///  - soft: the posterior model weights w₁ = 1 / (1 + exp(-ln B₁₀ - ln o)), o the
///    prior odds of M₁ (default 1), from the BIC approximation of the evidence (Schwarz 1978;
///    Kass & Raftery, "Bayes factors", JASA 90, 1995, section 4.1.3: the Laplace evidence under
///    a unit-information prior),
///      ln B₁₀ = ½ Λ - (2/2) ln(3n)   (two spin components, 3n coordinates);
///    the estimate is the model average x = w₁ x₁ + w₀ x₀ with its error covariance under the
///    population (null_fraction; with null_fraction 0.5 the mixture's moments
///    P = w₁ P₁ + w₀ P₀ + w₁ w₀ (x₁ - x₀)(x₁ - x₀)ᵀ).
///  - soft-laplace: the same weights from the Laplace evidence under the fit's own prior,
///      ln B₁₀ = ½ Λ - ½ (ω̂ - ω₀)ᵀ Λ₀ (ω̂ - ω₀) - ½ ln det(I + Σ₀ I_d)
///    (MacKay, "Information Theory, Inference and Learning Algorithms", ch. 28: best-fit
///    likelihood times the Occam factor; ω̂ the MAP spin at t₀, Λ₀ = Σ₀⁻¹ the prior information,
///    I_d the window's information on ω at σ̂; position and velocity have the same flat prior
///    in both models and cancel). With the weak default prior its Occam factor is small: on
///    windows whose drag differs from the model's it keeps spurious spin (docs/results/
///    spin_prior.md), hence not the default.
///  - hard (default; the earlier rule): the free spin kept only when Λ exceeds the χ²(2)
///    quantile (default 9.21, p = 0.01), else the fixed fit; its covariance the chosen
///    estimate's error covariance under the population (mixture_covariance, null_fraction).
///    The default by measurement (docs/results/spin_prior.md): the model average of states is
///    not the average of the predictions where the drag depends on the spin axis (002 eq 3-5:
///    C_D = a_D + b_D cos φ, cos φ set by the axis of even a tiny spin), so on real windows
///    that say little the soft rule's small spin keeps the free fit's drag.
///  - free: the free fit alone.
/// In the soft and hard rules M₀'s spin covariance is the free fit's posterior covariance of ω
/// (what the window says about the spin), its cross terms zero. Where the window says little
/// (short, noisy, a model whose drag differs from the world's) the free fit trades drag for spin
/// and predicts worse than the prior; the rules lean to the prior there.
#pragma once

#include <string>

#include "topspin/estimation/trajectory_fit.h"

namespace topspin {
namespace estimation {

enum class SpinRule {
  kSoft,         ///< the model average with the posterior weights of the BIC evidence
  kSoftLaplace,  ///< the same with the Laplace evidence under the fit's own prior
  kHard,  ///< the likelihood-ratio test at chi2_threshold
  kFree,  ///< the free fit alone (no test)
};

/// "soft" | "soft-laplace" | "hard" | "free" -> the rule; false when unknown.
bool parseSpinRule(const std::string& s, SpinRule* rule);
const char* toString(SpinRule rule);

struct SpinEvidenceConfig {
  SpinRule rule = SpinRule::kHard;
  /// hard rule: Λ above which the free spin is kept: χ²(2) quantile (9.21: p = 0.01) [-].
  double chi2_threshold = 9.21;
  /// ln of the prior odds of "spin free" against M₀ in the posterior
  /// model weights [-].
  double prior_log_odds = 0.0;
  /// hard rule: the chosen estimate's covariance is its error covariance under the population
  /// (null_fraction), v_c P_c + v_o P_o + v_o (x_o - x_c)(x_o - x_c)ᵀ; false: the chosen
  /// fit's own (the spin block of M₀ the free fit's). The soft rules always report theirs.
  bool mixture_covariance = true;
  /// The fraction of spinless balls in the population the covariance is reported against
  /// [0, 1): the posterior weight of "spin" in the error covariance is v₁ = 1 / (1 + exp(-ln
  /// B₁₀ - ln((1 - f)/f))), and the covariance of an estimate x̂ is
  ///   v₁ (P₁ + (x₁ - x̂)(x₁ - x̂)ᵀ) + (1 - v₁) (P₀ + (x₀ - x̂)(x₀ - x̂)ᵀ).
  /// 0 (default): the spin prior is a continuous Gaussian, no ball has exactly zero spin, so
  /// v₁ = 1: the estimate's error covariance under the free fit's posterior; a fallback to
  /// zero carries the free spin's distance (issue 14: the NEES of the spin). 0.5 is the
  /// earlier covariance (the weights of prior odds 1). The estimate does not depend on it.
  double null_fraction = 0.0;
  /// M₀ holds ω at zero (default) instead of at the prior mean (the same for the default
  /// prior, whose mean is zero). For a learnt prior whose population mixes classes (no spin,
  /// topspin, backspin) the mean is the spin of none of them: falling back to it was worse than
  /// assuming no spin (docs/results/spin_prior.md). The free fit keeps the prior either way.
  /// Only where the prior makes zero spin plausible: its Mahalanobis distance² from the prior
  /// mean at most null_zero_max_d2 (χ²(3), p = 0.01); else (a confident prior away from
  /// zero) M₀ stays at the prior mean.
  bool null_at_zero = true;
  double null_zero_max_d2 = 11.34;
  /// Floor of the window's noise estimate σ̂ per axis [m] (noise-free windows).
  double min_noise = 1e-4;
};

/// The outcome of the test on the last window.
struct SpinEvidence {
  bool tested = false;      ///< both fits succeeded and the window had > 3 samples
  bool spin_kept = false;   ///< the free spin passed the test
  double statistic = 0.0;   ///< Λ [-]
  double noise = 0.0;       ///< σ̂ per axis from the free fit's residuals [m]
  double log_bayes_factor = 0.0;  ///< ln B₁₀ (free against fixed; BIC or Laplace) [-]
  double weight_free = 1.0;  ///< the posterior weight of the free fit (its weight in soft) [-]
};

/// Frame-after-frame fitter with the test; `config.estimate_spin` must be true (with false it
/// is the plain fixed-spin fit). config.spin_prior (or the full prior) is the prior mean.
class SpinEvidenceFitter {
 public:
  SpinEvidenceFitter(const physics::Model& model, const TrajectoryFitConfig& config = {},
                     const SpinEvidenceConfig& evidence = {});
  TrajectoryEstimate fit(const Observations& obs);
  void reset() {
    free_.reset();
    fixed_.reset();
  }
  const SpinEvidence& lastEvidence() const { return last_; }

 private:
  TrajectoryFitter free_, fixed_;
  SpinEvidenceConfig evidence_;
  SpinEvidence last_;
};

/// Decides between the two fits of one window (exposed for tests): the free estimate when the
/// data support it, else the fixed one with the free fit's spin covariance.
/// `posterior`: the free fit's spin posterior at t₀ (TrajectoryFitter::lastSpinPosterior) for
/// the soft-laplace rule's Occam factor; without it (nullptr or invalid) that rule falls back
/// to the BIC evidence of the soft rule.
TrajectoryEstimate chooseSpinEstimate(const TrajectoryEstimate& free_fit,
                                      const TrajectoryEstimate& fixed_fit, size_t samples,
                                      const SpinEvidenceConfig& evidence, SpinEvidence* out,
                                      const SpinPosterior* posterior = nullptr);

/// The soft-laplace rule's ln B₁₀ (header comment) from Λ, the free fit's spin posterior at t₀
/// and the ratio info_scale = σ_cfg² / σ̂² that rescales the window's information to the noise
/// it shows.
double spinLogBayesFactor(double statistic, const SpinPosterior& posterior, double info_scale);

/// One-shot convenience.
TrajectoryEstimate fitTrajectoryWithSpinEvidence(const Observations& obs,
                                                 const physics::Model& model,
                                                 const TrajectoryFitConfig& config = {},
                                                 const SpinEvidenceConfig& evidence = {},
                                                 SpinEvidence* out = nullptr);

}  // namespace estimation
}  // namespace topspin
