/// @file The model audit (docs/design/contracts.md section 8): fit the current model to measured
/// trajectories, show what it gets wrong out of sample, name the cause by greedy forward
/// selection over the effect vocabulary (k-fold over trajectories, per-trajectory AIC penalty,
/// one-sided Wilcoxon signed-rank test), extend the model and measure the gain.
#pragma once

#include <functional>
#include <map>
#include <string>
#include <vector>

#include "topspin/audit/extension.h"
#include "topspin/audit/fit.h"
#include "topspin/io/trajectory_csv.h"
#include "topspin/physics/model.h"

namespace topspin {
namespace audit {

struct AuditOptions {
  int folds = 3;               ///< k of the k-fold split over trajectories
  double alpha = 0.001;        ///< significance level of each candidate's test
  double min_gain = 0.03;      ///< least relative held-out RMSE gain a finding must bring [-]
  int max_findings = 4;        ///< greedy rounds at most
  /// A round that finds no single candidate tries the pairs of its best this many candidates
  /// jointly (0: no pair step; docs/design/audit.md, selection rule 3).
  int pair_candidates = 4;
  /// In a pair, each member must improve on the other alone at this level (a check that
  /// neither is a passenger; the pair's own test is at alpha n / (n (n - 1) / 2)).
  double pair_member_alpha = 0.01;
  int threads = 2;             ///< worker threads (candidates x folds run in parallel)
  /// Structure left when the held-out RMSE exceeds this many noise sigmas (per axis)...
  double structure_ratio = 1.3;
  /// ... or the pooled lag-1 autocorrelation of held-out residuals exceeds this [-].
  double structure_rho = 0.35;
  /// Stated noise of measured spin columns per axis [rad/s]: spins whose median magnitude is
  /// below 3 x this (and 5 rad/s) do not support a spin effect.
  double spin_noise = 10.0;
  std::vector<std::string> candidates;  ///< effects to try (empty: the whole vocabulary())
  /// The fits' derivatives (the audit's blocks are forward differences: automatic keeps them;
  /// docs/results/fit_derivatives.md).
  Derivatives derivatives = Derivatives::kAutomatic;
  std::function<void(const std::string&)> progress;  ///< progress lines (may be empty)
};

/// Held-out errors of one model (all trajectories, each held out once).
struct StageErrors {
  double rmse_m = 0.0;                      ///< position RMSE over all samples [m]
  Eigen::Vector3d rmse_pre = Eigen::Vector3d::Zero();   ///< per axis, before the bounce [m]
  Eigen::Vector3d rmse_post = Eigen::Vector3d::Zero();  ///< per axis, after the bounce [m]
  double bounce_err_median_m = -1.0;  ///< predicted vs measured bounce (x, y) [m], -1 if none
  double hit_err_median_m = -1.0;     ///< predicted vs measured last point (y, z) [m], -1
  int predicted = 0;                  ///< trajectories with a bounce/hit prediction
  std::vector<double> traj_rmse_m;    ///< per trajectory [m]
  double rho1 = 0.0;                  ///< pooled lag-1 autocorrelation of residuals [-]
};

/// The score of one candidate in one greedy round.
struct CandidateScore {
  std::string effect;
  double rmse_m = 0.0;      ///< held-out RMSE with the candidate [m]
  double score = 0.0;       ///< Σ per-trajectory penalised AIC gain [-]
  double p_value = 1.0;     ///< one-sided Wilcoxon signed-rank p
  int improved = 0;         ///< trajectories whose penalised gain is > 0
  bool significant = false;
};

struct Finding {
  std::string effect;
  /// "base" (rebound_law: the base's law replaced), "spin" (spin_measurement_frame: the
  /// measured spin corrected) or "effect" (the greedy selection).
  std::string stage = "effect";
  std::map<std::string, std::string> labels;  ///< e.g. "law": "per_axis_restitution"
  std::map<std::string, double> parameters;  ///< fitted on all trajectories
  double rmse_before_m = 0.0, rmse_after_m = 0.0;
  StageErrors before, after;
  double p_value = 1.0;
  std::string evidence;
};

struct ResidualRow {
  std::string stage, trajectory;
  double t = 0.0, t_bounce_rel = 0.0;  ///< [s]; time since the measured bounce (NaN if none)
  Eigen::Vector3d r = Eigen::Vector3d::Zero();  ///< model - measured [m]
};

struct AuditReport {
  std::string verdict;  ///< "explained" | "none" | "unexplained"
  std::string verdict_reason;
  double noise_sigma_m = 0.0;
  double base_rmse_m = 0.0, final_rmse_m = 0.0;
  StageErrors base, final_errors;
  std::vector<Finding> findings;
  std::vector<std::vector<CandidateScore>> rounds;
  std::vector<std::string> trajectory_ids;
  int samples = 0, folds = 0;
  bool spin_known = true;
  /// The flight before the bounce supports a spin (measured spin columns above their noise, or
  /// latent spins that win on the pre-bounce flights alone against drag, wind and gravity).
  bool spin_supported = false;
  bool latent_spin = false;       ///< the base carries a per-trajectory latent spin
  std::string spin_evidence;      ///< one sentence: why the spin is (not) supported
  double spin_evidence_p = 1.0;   ///< Wilcoxon p of the pre-bounce test (1: not run)
  double spin_evidence_gain = 0.0;  ///< its pooled held-out RMSE gain on the pre-bounce flights
  std::string rebound_law;        ///< the law the final model uses ("" = the base's own)
  std::vector<CandidateScore> law_candidates;  ///< the rebound-law stage (vs the base's law)
  std::vector<std::string> base_parameter_names;
  std::vector<double> final_theta;
  std::vector<std::string> final_parameter_names;
  physics::Model final_model;
  std::vector<ResidualRow> residuals;  ///< held-out residuals of the base and final models
  double seconds = 0.0;
};

/// Thrown for data the audit cannot use (too few trajectories or samples).
class AuditError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// The audit's effect vocabulary: sim::effectNames() plus rebound_law and
/// spin_measurement_frame (docs/design/contracts.md section 8).
const std::vector<std::string>& vocabulary();

/// Runs the audit on trajectories in the `table` frame with `base` as the current model.
AuditReport runAudit(const std::vector<io::Trajectory>& trajectories, const physics::Model& base,
                     const AuditOptions& options = {});

/// report.json (docs/design/contracts.md section 8 keys plus more).
std::string reportJson(const AuditReport& report);
/// report.md; `plots` are PNG file names to embed, `plot_note` says why plots are missing.
std::string reportMarkdown(const AuditReport& report, const std::vector<std::string>& plots,
                           const std::string& plot_note);
/// Held-out residuals as CSV: stage,trajectory,t,t_bounce_rel,rx,ry,rz.
std::string residualCsv(const AuditReport& report);

}  // namespace audit
}  // namespace topspin
