/// @file Least-squares fits of a ModelSpec to measured trajectories (Ceres, numeric
/// derivatives through the RK4 propagator with its exact bounce location): per-trajectory
/// latent state alone (shared parameters fixed), or jointly with the shared parameters.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

#include "topspin/audit/extension.h"
#include "topspin/io/trajectory_csv.h"

namespace ceres {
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

/// Latent vector of one trajectory: p0 [m], v0 [m/s] at t[0], then the spin [rad/s] if latent.
using Latent = std::vector<double>;

/// Positions predicted at the first `n` sample times of `d` by model `m` from latent `x`.
/// `theta` (m's shared parameters) maps the measured spin when spec.mapsSpin(); nullptr: the
/// spin as measured.
std::vector<Eigen::Vector3d> predictPositions(const ModelSpec& spec, const physics::Model& m,
                                              const double* x, const FitData& d, size_t n,
                                              const double* theta = nullptr);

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
