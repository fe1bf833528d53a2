#include "topspin/audit/fit.h"

#include <algorithm>
#include <cmath>

#include <ceres/ceres.h>

#include "topspin/physics/propagator.h"

namespace topspin {
namespace audit {

namespace {

physics::BallState stateFrom(const ModelSpec& spec, const double* x, const FitData& d,
                             const double* theta) {
  physics::BallState s;
  s.t = d.t[0];
  s.p = Eigen::Vector3d(x[0], x[1], x[2]);
  s.v = Eigen::Vector3d(x[3], x[4], x[5]);
  if (spec.latentSpin()) {
    s.w = Eigen::Vector3d(x[6], x[7], x[8]);
  } else if (spec.spin_known) {
    s.w = spec.mapsSpin() ? Eigen::Vector3d(spec.spinMap(theta) * d.spin) : d.spin;
  }
  return s;
}

ceres::CostFunction* makeCost(const ModelSpec& spec, const FitData& d, size_t n_use,
                              const double* fixed_theta) {
  return makeTrajectoryCost(spec, d, n_use, fixed_theta);  // forward differences as fallback
}

/// Solves with the fits' common settings (tolerances 1e-9 / 1e-10, one thread, silent);
/// returns the final sum of squares (2 x Ceres' cost).
double solveQuietly(ceres::Problem* problem, ceres::LinearSolverType solver, int iterations) {
  ceres::Solver::Options opt;
  opt.linear_solver_type = solver;
  opt.max_num_iterations = iterations;
  opt.function_tolerance = 1e-9;
  opt.parameter_tolerance = 1e-10;
  opt.num_threads = 1;
  opt.logging_type = ceres::SILENT;
  ceres::Solver::Summary summary;
  ceres::Solve(opt, problem, &summary);
  return 2.0 * summary.final_cost;
}

void boundTheta(const ModelSpec& spec, ceres::Problem* problem, double* th) {
  for (int i = 0; i < spec.sharedDim(); ++i) {
    double lo, hi;
    spec.bounds(i, &lo, &hi);
    th[i] = std::clamp(th[i], lo, hi);
    problem->SetParameterLowerBound(th, i, lo);
    problem->SetParameterUpperBound(th, i, hi);
  }
}

/// w (x_spin - mu): a Gaussian prior on the latent spin in the units of the position residuals.
struct SpinPriorCost {
  Eigen::Vector3d mu;
  double w;
  template <typename T>
  bool operator()(const T* x, T* r) const {
    for (int i = 0; i < 3; ++i) r[i] = T(w) * (x[6 + i] - T(mu[i]));
    return true;
  }
};

}  // namespace

double fitLatentWithSpinPrior(const ModelSpec& spec, const std::vector<double>& theta,
                              const FitData& d, size_t n_use, const Eigen::Vector3d& mu,
                              double weight, Latent* x) {
  *x = resizeLatent(spec, *x);
  ceres::Problem problem;
  problem.AddResidualBlock(makeCost(spec, d, n_use, theta.data()), nullptr, x->data());
  if (spec.latentSpin() && weight > 0)
    problem.AddResidualBlock(
        new ceres::AutoDiffCostFunction<SpinPriorCost, 3, 9>(new SpinPriorCost{mu, weight}),
        nullptr, x->data());
  boundLatentSpin(spec, &problem, x->data());
  solveQuietly(&problem, ceres::DENSE_QR, 50);
  return trajectorySsr(spec, spec.model(theta.data()), *x, d, theta.data());
}

void boundLatentSpin(const ModelSpec& spec, ceres::Problem* problem, double* x) {
  if (!spec.latentSpin()) return;
  for (int i = 6; i < 9; ++i) {
    x[i] = std::clamp(x[i], -kMaxLatentSpin, kMaxLatentSpin);
    problem->SetParameterLowerBound(x, i, -kMaxLatentSpin);
    problem->SetParameterUpperBound(x, i, kMaxLatentSpin);
  }
}

std::vector<Eigen::Vector3d> predictPositions(const ModelSpec& spec, const physics::Model& m,
                                              const double* x, const FitData& d, size_t n,
                                              const double* theta) {
  physics::Propagator prop(m);
  const std::vector<double> times(d.t.begin(), d.t.begin() + static_cast<long>(n));
  const std::vector<physics::BallState> st =
      prop.statesAt(stateFrom(spec, x, d, theta), times, kFitStep);
  std::vector<Eigen::Vector3d> out(n);
  for (size_t k = 0; k < n; ++k) out[k] = st[k].p;
  return out;
}

Latent initialLatent(const ModelSpec& spec, const FitData& d) {
  const double g = spec.base.flight.gravity;
  size_t n = std::min<size_t>(d.size(), 8);
  if (d.bounce_index > 0) n = std::min<size_t>(n, static_cast<size_t>(d.bounce_index));
  n = std::max<size_t>(n, std::min<size_t>(d.size(), 2));
  // Least squares of q(t) = a + b (t - t0) per axis, z corrected for gravity.
  double st = 0, stt = 0;
  Eigen::Vector3d sq = Eigen::Vector3d::Zero(), stq = Eigen::Vector3d::Zero();
  for (size_t k = 0; k < n; ++k) {
    const double tau = d.t[k] - d.t[0];
    Eigen::Vector3d q = d.p[k];
    q.z() += 0.5 * g * tau * tau;
    st += tau;
    stt += tau * tau;
    sq += q;
    stq += tau * q;
  }
  const double nn = static_cast<double>(n), det = nn * stt - st * st;
  Latent x(static_cast<size_t>(spec.latentDim()), 0.0);
  for (int i = 0; i < 3; ++i) {
    const double b = det > 1e-15 ? (nn * stq[i] - st * sq[i]) / det : 0.0;
    const double a = (sq[i] - b * st) / nn;
    x[static_cast<size_t>(i)] = a;
    x[static_cast<size_t>(3 + i)] = b;
  }
  return x;
}

Latent resizeLatent(const ModelSpec& spec, const Latent& x) {
  Latent y = x;
  y.resize(static_cast<size_t>(spec.latentDim()), 0.0);
  return y;
}

double fitLatent(const ModelSpec& spec, const std::vector<double>& theta, const FitData& d,
                 size_t n_use, Latent* x) {
  *x = resizeLatent(spec, *x);
  ceres::Problem problem;
  problem.AddResidualBlock(makeCost(spec, d, n_use, theta.data()), nullptr, x->data());
  boundLatentSpin(spec, &problem, x->data());
  return solveQuietly(&problem, ceres::DENSE_QR, 50);
}

double fitLatentProgressive(const ModelSpec& spec, const std::vector<double>& theta,
                            const FitData& d, Latent* x, bool restart) {
  *x = restart ? initialLatent(spec, d) : resizeLatent(spec, *x);
  size_t w = d.bounce_index > 6 ? static_cast<size_t>(d.bounce_index - 1) : 8;
  while (w < d.size()) {
    fitLatent(spec, theta, d, w, x);
    w = static_cast<size_t>(1.6 * static_cast<double>(w));
  }
  return fitLatent(spec, theta, d, d.size(), x);
}

double trajectorySsr(const ModelSpec& spec, const physics::Model& m, const Latent& x,
                     const FitData& d, const double* theta) {
  const auto pred = predictPositions(spec, m, x.data(), d, d.size(), theta);
  double s = 0.0;
  for (size_t k = 0; k < d.size(); ++k) s += (pred[k] - d.p[k]).squaredNorm();
  return s;
}

double fitJoint(const ModelSpec& spec, const std::vector<FitData>& data,
                const std::vector<int>& which, std::vector<Latent>* latents,
                std::vector<double>* theta, double sigma) {
  theta->resize(static_cast<size_t>(spec.sharedDim()), 0.0);
  ceres::Problem problem;
  for (int i : which) {
    Latent& x = (*latents)[static_cast<size_t>(i)];
    x = resizeLatent(spec, x);
    const FitData& d = data[static_cast<size_t>(i)];
    ceres::LossFunction* loss =
        sigma > 0 ? new ceres::CauchyLoss(std::sqrt(12.0 * static_cast<double>(d.size())) * sigma)
                  : nullptr;
    problem.AddResidualBlock(makeCost(spec, d, d.size(), nullptr), loss, x.data(),
                             theta->data());
    boundLatentSpin(spec, &problem, x.data());
  }
  boundTheta(spec, &problem, theta->data());
  return solveQuietly(&problem, ceres::DENSE_SCHUR, 40);
}

}  // namespace audit
}  // namespace topspin
