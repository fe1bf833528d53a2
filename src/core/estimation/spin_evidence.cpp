#include "topspin/estimation/spin_evidence.h"

#include <algorithm>
#include <cmath>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>

#include "topspin/estimation/flight_dynamics.h"

namespace topspin {
namespace estimation {

namespace {

/// M₀ at zero: asked for, the spin estimated, and zero plausible under the prior.
bool nullAtZero(const TrajectoryFitConfig& c, const SpinEvidenceConfig& e) {
  if (!e.null_at_zero || !c.estimate_spin) return false;
  const Eigen::Matrix3d cov = c.spin_prior_full
                                  ? c.spin_prior_covariance
                                  : Eigen::Matrix3d(Eigen::Matrix3d::Identity() *
                                                    c.spin_prior_sigma * c.spin_prior_sigma);
  const Eigen::LDLT<Eigen::Matrix3d> ldlt(cov);
  const double d2 = c.spin_prior.dot(ldlt.solve(c.spin_prior));
  return ldlt.info() == Eigen::Success && std::isfinite(d2) && d2 <= e.null_zero_max_d2;
}

TrajectoryFitConfig fixedConfig(TrajectoryFitConfig c, bool at_zero) {
  c.estimate_spin = false;  // ω held at c.spin_prior, the prior mean (full prior or not)
  if (at_zero) c.spin_prior.setZero();
  return c;
}

/// The posterior weight of "spin" in a population with a fraction null_fraction of spinless
/// balls, from the log Bayes factor of spin against none: 1 when the fraction is 0.
double populationWeight(double log_b, double null_fraction) {
  if (!(null_fraction > 0.0)) return 1.0;
  if (null_fraction >= 1.0) return 0.0;
  const double z = log_b + std::log((1.0 - null_fraction) / null_fraction);
  return z > 0 ? 1.0 / (1.0 + std::exp(-z)) : std::exp(z) / (1.0 + std::exp(z));
}

}  // namespace

bool parseSpinRule(const std::string& s, SpinRule* rule) {
  if (s == "soft") *rule = SpinRule::kSoft;
  else if (s == "soft-laplace") *rule = SpinRule::kSoftLaplace;
  else if (s == "hard") *rule = SpinRule::kHard;
  else if (s == "free") *rule = SpinRule::kFree;
  else return false;
  return true;
}

const char* toString(SpinRule rule) {
  switch (rule) {
    case SpinRule::kSoft: return "soft";
    case SpinRule::kSoftLaplace: return "soft-laplace";
    case SpinRule::kHard: return "hard";
    case SpinRule::kFree: return "free";
  }
  return "soft";
}

double spinLogBayesFactor(double statistic, const SpinPosterior& posterior, double info_scale) {
  const Eigen::Matrix3d& L0 = posterior.prior_information;
  // The window's information on ω at the configured σ (posterior minus prior), rescaled to σ̂.
  const Eigen::Matrix3d post_info = posterior.covariance.inverse();
  Eigen::Matrix3d data_info = post_info - L0;
  data_info = 0.5 * (data_info + data_info.transpose());
  // Numerically the difference may be slightly indefinite: clip its eigenvalues at zero.
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(data_info);
  const Eigen::Vector3d lam = es.eigenvalues().cwiseMax(0.0);
  data_info = es.eigenvectors() * lam.asDiagonal() * es.eigenvectors().transpose();
  data_info *= info_scale;
  // ln det(I + Σ₀ I_d) = ln det(Λ₀ + I_d) - ln det(Λ₀).
  const double occam = std::log((L0 + data_info).determinant()) - std::log(L0.determinant());
  const Eigen::Vector3d d = posterior.spin - posterior.prior_mean;
  return 0.5 * statistic - 0.5 * d.dot(L0 * d) - 0.5 * occam;  // MacKay ch. 28, Laplace
}

TrajectoryEstimate chooseSpinEstimate(const TrajectoryEstimate& free_fit,
                                      const TrajectoryEstimate& fixed_fit, size_t samples,
                                      const SpinEvidenceConfig& evidence, SpinEvidence* out,
                                      const SpinPosterior* posterior) {
  SpinEvidence ev;
  if (!fixed_fit.ok || samples <= 3 || evidence.rule == SpinRule::kFree) {
    if (out) *out = ev;
    return free_fit;
  }
  if (!free_fit.ok) {
    ev.weight_free = 0.0;
    if (out) *out = ev;
    return fixed_fit;
  }
  const double n = static_cast<double>(samples);
  const double ss_free = n * free_fit.rms * free_fit.rms;     // Σ |r|² [m²]
  const double ss_fixed = n * fixed_fit.rms * fixed_fit.rms;  // Σ |r|² [m²]
  const double dof = std::max(1.0, 3.0 * n - 9.0);           // 3 coordinates, 9 parameters
  ev.noise = std::max(evidence.min_noise, std::sqrt(ss_free / dof));
  ev.statistic = (ss_fixed - ss_free) / (ev.noise * ev.noise);
  ev.tested = std::isfinite(ev.statistic);
  if (!ev.tested) {
    if (out) *out = ev;
    return free_fit;
  }
  // M₀'s spin: held (zero or the prior mean); its uncertainty what the free fit's posterior says.
  TrajectoryEstimate e0 = fixed_fit;
  if (free_fit.has_cov && e0.has_cov) {
    e0.cov.block<6, 3>(0, 6).setZero();
    e0.cov.block<3, 6>(6, 0).setZero();
    e0.cov.bottomRightCorner<3, 3>() = free_fit.cov.bottomRightCorner<3, 3>();
  }
  e0.iterations += free_fit.iterations;
  // The posterior weights of the two models (BIC, or Laplace for soft-laplace).
  double log_b = 0.5 * ev.statistic - std::log(3.0 * n);  // BIC (Schwarz), two parameters
  if (evidence.rule == SpinRule::kSoftLaplace && posterior && posterior->valid &&
      posterior->covariance.determinant() > 0.0 &&
      posterior->prior_information.determinant() > 0.0) {
    const double s = posterior->noise_sigma / ev.noise;
    const double lb = spinLogBayesFactor(ev.statistic, *posterior, s * s);
    if (std::isfinite(lb)) log_b = lb;
  }
  ev.log_bayes_factor = log_b;
  const double z = log_b + evidence.prior_log_odds;
  const double w1 = z > 0 ? 1.0 / (1.0 + std::exp(-z)) : std::exp(z) / (1.0 + std::exp(z));
  ev.weight_free = w1;
  const State9 x1 = toState9(free_fit.state), x0 = toState9(e0.state);
  const bool covs = free_fit.has_cov && e0.has_cov;
  // The reported estimate's error covariance under the population (spin_evidence.h,
  // null_fraction): Σ_k v_k (P_k + (x_k - x̂)(x_k - x̂)ᵀ), v the posterior weights of the
  // population's prior odds; the estimator's own weights (prior_log_odds) only shrink x̂.
  const double v1 = populationWeight(log_b, evidence.null_fraction);
  auto errorCovariance = [&](const State9& xh) {
    const State9 d1 = x1 - xh, d0 = x0 - xh;
    return Matrix9(v1 * (free_fit.cov + d1 * d1.transpose()) +
                   (1.0 - v1) * (e0.cov + d0 * d0.transpose()));
  };
  if (evidence.rule == SpinRule::kHard) {
    ev.spin_kept = ev.statistic > evidence.chi2_threshold;
    if (out) *out = ev;
    TrajectoryEstimate e = ev.spin_kept ? free_fit : e0;
    if (evidence.mixture_covariance && covs) {
      e.cov = errorCovariance(ev.spin_kept ? x1 : x0);
      e.has_cov = e.cov.allFinite();
    }
    return e;
  }
  // Soft: the model average.
  ev.spin_kept = w1 >= 0.5;
  if (out) *out = ev;
  const double w0 = 1.0 - w1;
  TrajectoryEstimate e = free_fit;
  const State9 xh = w1 * x1 + w0 * x0;
  e.state = fromState9(xh, free_fit.state.t);
  if (covs) {
    e.cov = errorCovariance(xh);
    e.has_cov = e.cov.allFinite();
  }
  e.rms = std::sqrt(w1 * free_fit.rms * free_fit.rms + w0 * fixed_fit.rms * fixed_fit.rms);
  e.iterations = e0.iterations;
  return e;
}

SpinEvidenceFitter::SpinEvidenceFitter(const physics::Model& model,
                                       const TrajectoryFitConfig& config,
                                       const SpinEvidenceConfig& evidence)
    : free_(model, config),
      fixed_(model, fixedConfig(config, nullAtZero(config, evidence))),
      evidence_(evidence) {}

TrajectoryEstimate SpinEvidenceFitter::fit(const Observations& obs) {
  if (!free_.config().estimate_spin) {
    last_ = SpinEvidence();
    return fixed_.fit(obs);
  }
  const TrajectoryEstimate f = free_.fit(obs);
  const TrajectoryEstimate z = fixed_.fit(obs);
  size_t n = obs.size();
  if (free_.config().max_window > 0) n = std::min(n, free_.config().max_window);
  return chooseSpinEstimate(f, z, n, evidence_, &last_, &free_.lastSpinPosterior());
}

TrajectoryEstimate fitTrajectoryWithSpinEvidence(const Observations& obs,
                                                 const physics::Model& model,
                                                 const TrajectoryFitConfig& config,
                                                 const SpinEvidenceConfig& evidence,
                                                 SpinEvidence* out) {
  SpinEvidenceFitter f(model, config, evidence);
  TrajectoryEstimate e = f.fit(obs);
  if (out) *out = f.lastEvidence();
  return e;
}

}  // namespace estimation
}  // namespace topspin
