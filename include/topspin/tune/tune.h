/// @file Offline tuning (issue 8): fits the shared flight and rebound parameters of a model to
/// recorded flights with per-flight latent initial states (and spins when the data carry none),
/// reusing the audit's fitting engine (audit::ModelSpec, fitLatentProgressive, fitJoint).
/// Two objectives: robust least squares (Cauchy loss per flight, audit::fitJoint) and 000's
/// minimax (minimise the maximal position error over all samples), solved with Ceres as a
/// continuation of L_p norms of the per-sample errors, p = 4, 8, 16, 32: the residual of sample
/// k is s (|e_k| / s)^(p/2), so the cost is s^2 Σ (|e_k|/s)^p and ‖e‖_p -> max_k |e_k|.
/// Uncertainty: covariance σ̂² (JᵀJ)⁻¹ of the shared parameters from the Jacobian of the plain
/// position residuals at the optimum (latents included, Ceres DENSE_SVD), σ̂² = SSR / (m - n).
#pragma once

#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

#include "topspin/audit/extension.h"
#include "topspin/tune/segment.h"

namespace topspin {
namespace tune {

/// Too few flights, an unknown parameter name, and the like.
class TuneError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

enum class Objective { kLeastSquares, kMinimax };
/// "lsq" or "minimax"; false when unknown.
bool parseObjective(const std::string& s, Objective* o);
const char* toString(Objective o);

struct TuneOptions {
  Objective objective = Objective::kLeastSquares;
  /// Parameters to fit: e (restitution, always fitted), kd (drag scale), km (Magnus scale,
  /// spin known only), mu (friction), g (gravity), slope (restitution speed slope), table
  /// (table surface height), sd (spin drag c_DS of C_D += c_DS r|ω|/|u|, absolute, needs
  /// spin-axis-dependent aerodynamics and known or latent spin).
  std::vector<std::string> fit = {"e", "kd", "km", "mu"};
  bool spin_known = true;   ///< flights carry their spin; else a latent spin per flight
  double sigma = 0.003;     ///< position noise scale of the robust loss [m]
  size_t min_flights = 3;   ///< fewer flights is an error [-]
  int threads = 2;          ///< worker threads for the per-flight starts [-]
  /// A flight the base cannot fly (its start RMSE above max(exclude_factor x the median
  /// flight's, 10 sigma), or no finite start) is left out of the shared fit, named and counted
  /// in TuneResult::excluded; 0 keeps every flight [-].
  double exclude_factor = 5.0;
  std::function<void(const std::string&)> progress;  ///< progress lines, may be empty
  /// The fits' derivatives (automatic: in the joint blocks, which had central differences;
  /// docs/results/fit_derivatives.md).
  audit::Derivatives derivatives = audit::Derivatives::kAutomatic;
};

/// A flight left out of the shared fit, and why.
struct Exclusion {
  std::string id;
  std::string reason;     ///< one sentence a person can check
  double start_rmse_m = 0;  ///< its RMSE under the base model after its own start fit [m]
};

/// One fitted parameter in physical units.
struct Parameter {
  std::string name;   ///< "restitution", "k_d", "k_m", "friction", "gravity", ...
  double initial = 0; ///< the base model's value
  double value = 0;   ///< fitted value
  double sigma = 0;   ///< 1-σ uncertainty from the Jacobian (NaN when not identifiable)
};

struct TuneResult {
  physics::Model model;                 ///< the tuned model (write with modelToYaml)
  std::vector<Parameter> parameters;
  std::vector<double> theta;            ///< shared vector of the spec (audit names)
  std::vector<std::string> theta_names;
  Eigen::MatrixXd theta_cov;            ///< covariance of theta
  std::vector<audit::Latent> latents;   ///< per flight: p0, v0 [, spin]
  std::vector<Flight> flights;          ///< the flights fitted (the excluded left out)
  std::vector<Exclusion> excluded;      ///< flights the base cannot fly, left out
  Objective objective = Objective::kLeastSquares;
  double rmse_before_m = 0, rmse_after_m = 0;      ///< all samples, base vs tuned [m]
  double max_err_before_m = 0, max_err_after_m = 0;///< largest sample error [m]
  double median_err_after_m = 0;                   ///< median sample error [m]
  std::vector<double> flight_rmse_before_m, flight_rmse_after_m;  ///< per flight [m]
  size_t samples = 0;
  double seconds = 0;
};

/// The audit spec for the options (effects drag, magnus, bounce_spin_friction, gravity_bias,
/// restitution_speed_dependence as asked; magnus as latent spin when the spin is unknown).
audit::ModelSpec specFor(const physics::Model& base, const TuneOptions& opt);

/// Tunes `base` on the flights; throws TuneError for too few flights or bad options.
TuneResult tuneModel(const std::vector<Flight>& flights, const physics::Model& base,
                     const TuneOptions& opt);

/// Report of a result: Markdown or JSON text.
std::string reportMarkdown(const TuneResult& r);
std::string reportJson(const TuneResult& r);

}  // namespace tune
}  // namespace topspin
