/// @file Least-squares fits of a ModelSpec to measured trajectories (Ceres; derivatives by
/// forward-mode automatic differentiation through the flight law's RK4 and the saltation at
/// each located bounce, or by finite differences of whole propagations): per-trajectory
/// latent state alone (shared parameters fixed), or jointly with the shared parameters.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

#include "topspin/audit/extension.h"
#include "topspin/io/trajectory_csv.h"

namespace ceres {
class CostFunction;
class Problem;
}  // namespace ceres

namespace topspin {
namespace audit {

/// One measured trajectory prepared for fitting (table frame).
struct FitData {
  std::string id;
  std::vector<double> t;           ///< sample times [s], increasing
  std::vector<Eigen::Vector3d> p;  ///< measured centre positions [m]
  Eigen::Vector3d spin = Eigen::Vector3d::Zero();  ///< known spin [rad/s] (spin_known specs)
  int bounce_index = -1;  ///< sample nearest the first measured bounce, -1 when none seen
  size_t size() const { return t.size(); }
};

/// The fits' RK4 step bound [s] (sample times and bounces cut steps shorter).
constexpr double kFitStep = 0.01;

/// Latent vector of one trajectory: p0 [m], v0 [m/s] at t[0], then the spin [rad/s] if latent.
using Latent = std::vector<double>;

/// Positions predicted at the first `n` sample times of `d` by model `m` from latent `x`.
/// `theta` (m's shared parameters) maps the measured spin when spec.mapsSpin(); nullptr: the
/// spin as measured.
std::vector<Eigen::Vector3d> predictPositions(const ModelSpec& spec, const physics::Model& m,
                                              const double* x, const FitData& d, size_t n,
                                              const double* theta = nullptr);

/// predictPositions (the physics::Propagator's positions, unchanged) with their Jacobian:
/// 3n rows (sample k, axis i at row 3k + i), columns the latent x (spec.latentDim()) and, when
/// `with_theta`, θ (spec.sharedDim()) after it. Forward-mode automatic differentiation
/// (ceres::Jet) through the flight law's RK4 (physics/flight_law.h) on the Propagator's steps,
/// the coefficients as Jets over θ; at each table bounce (located by physics' event locator)
/// the saltation: the contact time's derivative and the rebound law's. The map θ -> the model's
/// coefficients, table height and rebound law, and the rebound law itself (closed forms, no
/// flight) are differentiated by central differences; p_x0, p_y0 have unit columns (nothing
/// depends on them). False (nothing usable in *jacobian) when the differentiated pass does not
/// reproduce the Propagator's positions to 1e-6 m (a net or floor event, a grazing contact) or
/// the block has more than 20 derivative entries (latentDim - 2 + sharedDim): the caller falls
/// back to finite differences.
bool predictPositionsJacobian(const ModelSpec& spec, const double* theta, const double* x,
                              const FitData& d, size_t n, bool with_theta,
                              std::vector<Eigen::Vector3d>* positions, Eigen::MatrixXd* jacobian);

/// The residual block of one trajectory's first n_use samples, parameter blocks the latent x
/// and (unless fixed_theta is given) θ. Power <= 2: per axis, p_model(t_k) - p_measured(t_k);
/// power p > 2: one per sample, s (|e_k|^2 / s^2 + 1e-18)^(p/4) with s = `scale` [m] (the L_p
/// continuation toward the minimax, tune's). Finite differences are central when `central`
/// (tune's joint blocks) else forward (the audit's, the start fits); spec.derivatives says
/// where automatic ones (predictPositionsJacobian, falling back to the finite differences
/// where it returns false) replace them: kAutomatic the central ones only (where they were
/// measured faster), kEverywhere all, kNumeric none.
ceres::CostFunction* makeTrajectoryCost(const ModelSpec& spec, const FitData& d, size_t n_use,
                                        const double* fixed_theta, double power = 2.0,
                                        double scale = 1.0, bool central = false);

/// Initial state at t[0] of `d`, size spec.latentDim(): linear fit (x, y) and a fit with
/// gravity (z) of the first samples before any bounce; spin latent starts at 0.
Latent initialLatent(const ModelSpec& spec, const FitData& d);

/// Brings a latent vector to spec.latentDim() (appends a zero spin or drops it).
Latent resizeLatent(const ModelSpec& spec, const Latent& x);

/// Largest latent spin component [rad/s]: beyond what a table-tennis ball reaches (elite
/// strokes ~150 rev/s = 940 rad/s). The spin along the velocity moves neither Magnus (ω × u = 0)
/// nor, with b_D = 0 and no spin drag, the drag: without a bound a short window lets it run
/// off along that null direction (seen: 1.4e5 rad/s on a real flight) and the fit diverges.
constexpr double kMaxLatentSpin = 1000.0;

/// Bounds the spin block (indices 6-8) of latent `x` to ±kMaxLatentSpin when the spec's spin
/// is latent; clamps a start outside the bounds onto them first.
void boundLatentSpin(const ModelSpec& spec, ceres::Problem* problem, double* x);

/// Fits the latent of one trajectory on its first `n_use` samples with θ fixed; returns the
/// sum of squared residuals [m^2] over those samples and updates *x.
double fitLatent(const ModelSpec& spec, const std::vector<double>& theta, const FitData& d,
                 size_t n_use, Latent* x);

/// fitLatent with a Gaussian prior on the latent spin: residual weight (ω - mu) added to the
/// position residuals [m] (weight = σ_position / σ_spin [m s/rad]). Returns the positions'
/// sum of squares alone over all samples of `d` [m^2].
double fitLatentWithSpinPrior(const ModelSpec& spec, const std::vector<double>& theta,
                              const FitData& d, size_t n_use, const Eigen::Vector3d& mu,
                              double weight, Latent* x);

/// Robust start for one trajectory: fits on a window that grows from the first samples (past
/// the first bounce) to all of them, each fit starting from the last; returns the final SSR.
/// With `restart` false the fit starts from *x (resized) instead of the first samples' state.
double fitLatentProgressive(const ModelSpec& spec, const std::vector<double>& theta,
                            const FitData& d, Latent* x, bool restart = true);

/// Sum of squared residuals [m^2] of one trajectory (all samples) for θ and latent x.
double trajectorySsr(const ModelSpec& spec, const physics::Model& m, const Latent& x,
                     const FitData& d, const double* theta = nullptr);

/// Joint fit of the shared θ and the latents of the trajectories `which` (indices into data);
/// latents and θ are starting points and results. Each trajectory's block of squares s goes
/// through a Cauchy loss of scale 12 n σ² (n samples, σ = `sigma` [m], 0: plain least
/// squares) so that one trajectory in a wrong basin cannot drag the shared parameters.
/// Returns the total sum of squares [m^2].
double fitJoint(const ModelSpec& spec, const std::vector<FitData>& data,
                const std::vector<int>& which, std::vector<Latent>* latents,
                std::vector<double>* theta, double sigma = 0.0);

}  // namespace audit
}  // namespace topspin
