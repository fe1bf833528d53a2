#include "topspin/estimation/trajectory_fit.h"

#include <cmath>
#include <limits>
#include <memory>

#include <ceres/ceres.h>

#include "topspin/estimation/flight_dynamics.h"
#include "topspin/estimation/polynomial_fit.h"
#include "topspin/estimation/window_flow.h"

namespace topspin {
namespace estimation {

namespace {

/// The whole window in one residual block (per-block overhead dominates Ceres on small
/// problems): r_i = (p̂(t_i; x₀) - z_i) / σ for every observation (002 eq 14), each passed
/// through the Huber loss ρ(s) = s (s <= δ²), 2δ√s - δ² (s > δ²), s = |r_i|², as
/// r̃_i = √(ρ/s) r_i with J̃_i = ρ' / √(ρ/s) J_i: |r̃_i|² = ρ(s) and J̃ᵀr̃ = ρ' Jᵀr, the exact
/// gradient of the robust cost, so Levenberg-Marquardt converges to the robust minimum.
class WindowCost : public ceres::CostFunction {
 public:
  WindowCost(const physics::Model& model, WindowFlow* cache, const Observations& obs,
             double sigma, double huber)
      : model_(model), cache_(cache), obs_(obs), inv_sigma_(1.0 / sigma), delta_(huber) {
    set_num_residuals(static_cast<int>(3 * obs.size()));
    mutable_parameter_block_sizes()->push_back(6);
    mutable_parameter_block_sizes()->push_back(3);
  }
  bool Evaluate(double const* const* params, double* residuals,
                double** jacobians) const override {
    const bool jac = jacobians && (jacobians[0] || jacobians[1]);
    State9 x;
    x << params[0][0], params[0][1], params[0][2], params[0][3], params[0][4], params[0][5],
        params[1][0], params[1][1], params[1][2];
    // Jacobians at a trial point too: near the minimum (frame after frame) trial points are
    // accepted, and Ceres then asks for the Jacobian at the same point.
    cache_->ensure(model_, obs_.t, x, true);
    for (size_t i = 0; i < obs_.size(); ++i) {
      const Eigen::Vector3d r = (cache_->position(i) - obs_.p[i]) * inv_sigma_;
      const double s = r.squaredNorm();
      double scale = 1.0, jscale = 1.0;  // √(ρ/s) and ρ'/√(ρ/s)
      if (s > delta_ * delta_) {
        const double rho = 2.0 * delta_ * std::sqrt(s) - delta_ * delta_;
        const double drho = delta_ / std::sqrt(s);
        scale = std::sqrt(rho / s);
        jscale = drho / scale;
      }
      Eigen::Map<Eigen::Vector3d>(residuals + 3 * i) = scale * r;
      if (!jac) continue;
      const Eigen::Matrix<double, 3, 9>& J = cache_->jacobian(i);
      if (jacobians[0]) {
        Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, 6, Eigen::RowMajor>> J_pv(
            jacobians[0], num_residuals(), 6);
        J_pv.middleRows<3>(3 * i) = J.leftCols<6>() * (inv_sigma_ * jscale);
      }
      if (jacobians[1]) {
        Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>> J_w(
            jacobians[1], num_residuals(), 3);
        J_w.middleRows<3>(3 * i) = J.rightCols<3>() * (inv_sigma_ * jscale);
      }
    }
    for (int k = 0; k < num_residuals(); ++k)
      if (!std::isfinite(residuals[k])) return false;
    return true;
  }

 private:
  const physics::Model& model_;
  WindowFlow* cache_;
  const Observations& obs_;
  double inv_sigma_, delta_;
};

/// Weak prior L (ω - ω₀), LᵀL = I/σ² + u uᵀ (1/σ∥² - 1/σ²): isotropic σ, and σ∥ along the
/// unit velocity u, the component the flight alone cannot see (it is seen through a bounce).
class SpinPrior : public ceres::SizedCostFunction<3, 3> {
 public:
  SpinPrior(const Eigen::Vector3d& w0, double sigma, double sigma_parallel,
            const Eigen::Vector3d& u)
      : SpinPrior(w0, Eigen::Matrix3d(Eigen::Matrix3d::Identity() / (sigma * sigma) +
                                      u * u.transpose() *
                                          (1.0 / (sigma_parallel * sigma_parallel) -
                                           1.0 / (sigma * sigma)))) {}
  /// From the information matrix (inverse covariance) of ω [1/(rad/s)^2].
  SpinPrior(const Eigen::Vector3d& w0, const Eigen::Matrix3d& info) : w0_(w0) {
    L_ = info.llt().matrixU();
    info_ = info;
  }
  bool Evaluate(double const* const* params, double* residuals,
                double** jacobians) const override {
    Eigen::Map<Eigen::Vector3d> r(residuals);
    r = L_ * (Eigen::Map<const Eigen::Vector3d>(params[0]) - w0_);
    if (jacobians && jacobians[0]) {
      Eigen::Map<Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> J(jacobians[0]);
      J = L_;
    }
    return true;
  }
  const Eigen::Matrix3d& information() const { return info_; }

 private:
  Eigen::Vector3d w0_;
  Eigen::Matrix3d L_;
  Eigen::Matrix3d info_;
};

/// Spin guess from 000 eq (32) with a fit's (mean) acceleration: the part ⊥ v,
/// ω = v × (a + k_d |v| v + g ẑ) / (k_m |v|²), at the mean drag/lift factors, at most 800 rad/s.
bool spinFromAcceleration(const PolynomialFit& fit, const physics::Model& model,
                          Eigen::Vector3d* w) {
  const DynamicsConstants c = dynamicsConstants(model.flight);
  // The flight law's factors at cos φ = 0 and no spin drag (002 eq 1, 3: ρ S a_D / 2m, ρ V a_M / m).
  const physics::AeroFactors k = physics::aeroFactorsAt<double, double>(c, 0.0, 0.0);
  const double k_d = k.k_d, k_m = k.k_m;
  const Eigen::Vector3d u = fit.v - model.flight.wind;
  if (!(c.magnus && k_m > 0.0 && u.norm() > 0.5)) return false;
  const Eigen::Vector3d rhs =
      fit.a + (c.drag ? k_d : 0.0) * u.norm() * u + Eigen::Vector3d(0, 0, c.gravity);
  *w = u.cross(rhs) / (k_m * u.squaredNorm());
  if (w->norm() > 800.0) *w *= 800.0 / w->norm();
  return w->allFinite();
}

/// Initial guess: quadratic fit of the samples before the first bounce seen in the data;
/// *pre_bounce receives the number of samples before that bounce (obs.size() if none).
bool coldStart(const Observations& obs, const physics::Model& model, State9* x0,
               size_t* pre_bounce) {
  const double contact = model.table.surface_z + model.flight.ball.radius;
  size_t end = obs.size();
  for (size_t i = 1; i + 1 < obs.size(); ++i) {
    if (obs.p[i].z() < contact + 0.04 && obs.p[i].z() <= obs.p[i - 1].z() &&
        obs.p[i].z() < obs.p[i + 1].z()) {
      end = i + 1;
      break;
    }
  }
  *pre_bounce = end;
  Observations pre = obs.head(std::min<size_t>(end, 20));
  if (pre.size() < 3) pre = obs.head(std::min<size_t>(obs.size(), 20));
  PolynomialFit fit;
  if (!fitPolynomial(pre, pre.size() >= 5 ? 2 : 1, obs.t.front(), &fit)) return false;
  x0->setZero();
  x0->head<3>() = fit.p;
  x0->segment<3>(3) = fit.v;
  Eigen::Vector3d w;
  if (pre.size() >= 5 && spinFromAcceleration(fit, model, &w)) x0->tail<3>() = w;
  return true;
}

/// Spin from 000 eq (32) with a quadratic's (mean) acceleration over the samples before the
/// first bounce, evaluated at their middle, where velocity and mean acceleration are best
/// determined: a start for the fit that does not depend on the previous frames.
bool spinFromWindow(const Observations& pre, const physics::Model& model, Eigen::Vector3d* w) {
  if (pre.size() < 15) return false;
  PolynomialFit fit;
  if (!fitPolynomial(pre, 2, 0.5 * (pre.t.front() + pre.t.back()), &fit)) return false;
  return spinFromAcceleration(fit, model, w);
}

/// The covariance of the spin population the error covariance is reported against: the full
/// spin_population when given, else the full prior's, else isotropic spin_prior_sigma.
Eigen::Matrix3d populationCovariance(const TrajectoryFitConfig& c) {
  if (c.spin_population_given) return c.spin_population;
  if (c.spin_prior_full) return c.spin_prior_covariance;
  return Eigen::Matrix3d::Identity() * c.spin_prior_sigma * c.spin_prior_sigma;
}

/// 002's coefficients depend on the spin axis through cos φ (eq 3-5), whose derivative in ω
/// grows as 1/|ω⊥| (ω⊥ the spin ⊥ the horizontal velocity) and is undefined at ω⊥ = 0, where
/// C_D jumps by up to 2 b_D: the Gauss-Newton information there describes no finite
/// neighbourhood of the estimate (spin covariances down to 1e-5 rad/s on 002's η = 50 cases).
/// When ω⊥ = 0 lies inside the 99 % region of the posterior formed with the coefficients held
/// at the estimate's cos φ (the smooth part: Magnus and drag at fixed C_D, C_M), that
/// information (H, Φ at the last sample) replaces the linearisation through cos φ.
void singularAxisInformation(const physics::Model& model, const TrajectoryFitConfig& config,
                             const Observations& obs, const State9& sol,
                             const Eigen::Matrix3d& prior_info, Matrix9* H, Matrix9* Phi) {
  const DynamicsConstants c = dynamicsConstants(model.flight);
  if (!c.spin_axis_dependent) return;
  const Eigen::Vector3d u = sol.segment<3>(3) - model.flight.wind;
  const Eigen::Vector3d w = sol.tail<3>();
  Eigen::Vector3d uh(u.x(), u.y(), 0.0);
  if (uh.norm() < 1e-6) return;
  uh.normalize();
  // The coefficients of the estimate, held: a constant-coefficient model (000 eq 7-8 form).
  const physics::AeroFactors k = physics::aeroFactors<double, double>(c, u, w);
  physics::Model frozen = model;
  frozen.flight.aero = physics::AeroKind::kConstant;
  frozen.flight.k_d = k.k_d;
  frozen.flight.k_m = k.k_m;
  WindowFlow flow(frozen, config.max_step);
  flow.ensure(frozen, obs.t, sol, true);
  if (flow.size() != obs.size() || flow.bounces() > 0) return;
  Matrix9 Hf = Matrix9::Zero();
  for (size_t i = 0; i < obs.size(); ++i) Hf += flow.jacobian(i).transpose() * flow.jacobian(i);
  Hf /= config.noise_sigma * config.noise_sigma;
  Matrix9 Hp = Hf;
  Hp.bottomRightCorner<3, 3>() += prior_info;
  const Matrix9 Pf = Hp.ldlt().solve(Matrix9::Identity());
  // ω⊥ in an orthonormal basis of the plane ⊥ the horizontal velocity.
  Eigen::Matrix<double, 3, 2> B;
  B << Eigen::Vector3d::UnitZ().cross(uh), Eigen::Vector3d::UnitZ();
  const Eigen::Vector2d wp = B.transpose() * w;
  const Eigen::Matrix2d Pp = B.transpose() * Pf.bottomRightCorner<3, 3>() * B;
  const double d2 = wp.dot(Pp.ldlt().solve(wp));
  if (!Hf.allFinite() || !(d2 < 9.21)) return;  // χ²(2, 0.99)
  *H = Hf;
  *Phi = flow.lastPhi();
}

struct Solved {
  bool usable = false;
  std::string message;
  int iterations = 0;
  double cost = 0.0;  ///< final ½ Σ ρ(|r|²) including the prior [-]
  /// Cost decrease of the last step when the iteration limit stopped the solver.
  double last_decrease = 0.0;
};

/// One Levenberg-Marquardt solve of the window from *x0 (updated in place).
Solved solveWindow(const physics::Model& model, const TrajectoryFitConfig& config,
                   const Observations& obs, bool has_bounce, State9* x0, WindowFlow* cache,
                   Eigen::Matrix3d* prior_info, int max_iterations) {
  double pv[6], w[3];
  for (int k = 0; k < 6; ++k) pv[k] = (*x0)[k];
  for (int k = 0; k < 3; ++k) w[k] = (*x0)[6 + k];
  ceres::Problem problem;
  problem.AddResidualBlock(
      new WindowCost(model, cache, obs, config.noise_sigma, config.huber_sigmas), nullptr, pv, w);
  if (config.estimate_spin) {
    // The weakly seen component: along the horizontal velocity (002 eq 10 as a soft prior).
    Eigen::Vector3d u(x0->coeff(3), x0->coeff(4), 0.0);
    u = u.norm() > 1e-6 ? Eigen::Vector3d(u.normalized()) : Eigen::Vector3d::UnitX();
    auto* prior = config.spin_prior_full
                      ? new SpinPrior(config.spin_prior, config.spin_prior_covariance.inverse())
                      : new SpinPrior(config.spin_prior, config.spin_prior_sigma,
                                      has_bounce ? config.spin_prior_sigma
                                                 : config.spin_parallel_sigma,
                                      u);
    *prior_info = prior->information();
    problem.AddResidualBlock(prior, nullptr, w);
  } else {
    problem.SetParameterBlockConstant(w);
  }
  ceres::Solver::Options opt;
  opt.minimizer_type = ceres::TRUST_REGION;
  opt.trust_region_strategy_type = ceres::LEVENBERG_MARQUARDT;
  opt.linear_solver_type = ceres::DENSE_NORMAL_CHOLESKY;
  opt.max_num_iterations = max_iterations;
  opt.logging_type = ceres::SILENT;
  opt.minimizer_progress_to_stdout = false;
  opt.num_threads = 1;
  // Stop when the cost changes by less than 1e-7 relative, or the step is below 1e-8 of the
  // parameters (far below the noise): a warm-started frame then needs two or three steps.
  opt.function_tolerance = 1e-7;
  opt.parameter_tolerance = 1e-8;
  ceres::Solver::Summary summary;
  ceres::Solve(opt, &problem, &summary);
  Solved out;
  out.usable = summary.IsSolutionUsable();
  if (summary.termination_type == ceres::NO_CONVERGENCE && !summary.iterations.empty()) {
    const ceres::IterationSummary& last = summary.iterations.back();
    // A rejected step (the trust region shrank) has not absorbed the new sample either.
    out.last_decrease =
        last.step_is_successful ? last.cost_change : std::numeric_limits<double>::infinity();
  }
  out.message = summary.message;
  out.cost = summary.final_cost;
  out.iterations = static_cast<int>(summary.iterations.size());
  *x0 << pv[0], pv[1], pv[2], pv[3], pv[4], pv[5], w[0], w[1], w[2];
  cache->ensure(model, obs.t, *x0, true);  // the cache may hold a rejected trial point
  return out;
}

}  // namespace

TrajectoryFitter::TrajectoryFitter(const physics::Model& model, const TrajectoryFitConfig& config)
    : model_(model), config_(config) {}

TrajectoryEstimate TrajectoryFitter::fit(const Observations& all) {
  TrajectoryEstimate est;
  posterior_ = SpinPosterior();
  const std::string bad = all.validate();
  if (!bad.empty()) {
    est.message = bad;
    return est;
  }
  const size_t min_samples = config_.estimate_spin ? 5 : 3;
  if (all.size() < min_samples) {
    est.message = "needs at least " + std::to_string(min_samples) + " samples";
    return est;
  }
  Observations obs = all;
  if (config_.max_window > 0 && all.size() > config_.max_window) {
    obs.t.assign(all.t.end() - config_.max_window, all.t.end());
    obs.p.assign(all.p.end() - config_.max_window, all.p.end());
  }
  const double t0 = obs.t.front();
  State9 x0;
  size_t pre_bounce = obs.size();
  const bool cold = !(config_.warm_start && has_prev_ && prev_t0_ <= t0);
  if (!cold) {
    x0 = prev_t0_ == t0 ? State9(prev_x0_)
                        : flowWithBounces(model_, dynamicsConstants(model_.flight), prev_x0_,
                                          t0 - prev_t0_, config_.max_step);
  } else if (!coldStart(obs, model_, &x0, &pre_bounce)) {
    est.message = "cannot form an initial guess";
    return est;
  }
  if (!config_.estimate_spin) x0.tail<3>() = config_.spin_prior;

  int iterations = 0;
  if (cold && pre_bounce >= 8 && pre_bounce < obs.size()) {
    // Continuation: the flight before the bounce first, so that the rebound (non-smooth in the
    // spin) starts from a spin the flight already determines.
    const Observations pre = obs.head(pre_bounce);
    WindowFlow pre_cache(model_, config_.max_step);
    Eigen::Matrix3d info;
    const Solved s = solveWindow(model_, config_, pre, false, &x0, &pre_cache, &info,
                                 config_.max_iterations);
    iterations += s.iterations;
  }
  // The window's flow is kept from the last frame: warm-started at the same x(t₀), the new
  // frame's first evaluation integrates only the new interval.
  if (cold || flow_max_step_ != config_.max_step) flow_ = WindowFlow(model_, config_.max_step);
  flow_max_step_ = config_.max_step;
  WindowFlow& cache = flow_;
  Eigen::Matrix3d prior_info = Eigen::Matrix3d::Zero();
  cache.ensure(model_, obs.t, x0, true);
  const bool has_bounce = pre_bounce < obs.size() || cache.bounces() > 0;
  const int max_iterations =
      !cold && config_.warm_iterations > 0 ? config_.warm_iterations : config_.max_iterations;
  Solved solved =
      solveWindow(model_, config_, obs, has_bounce, &x0, &cache, &prior_info, max_iterations);
  iterations += solved.iterations;
  bool full_solve = max_iterations == config_.max_iterations;
  if (solved.usable && max_iterations < config_.max_iterations &&
      solved.last_decrease > config_.warm_tolerance) {
    full_solve = true;
    solved = solveWindow(model_, config_, obs, has_bounce, &x0, &cache, &prior_info,
                         config_.max_iterations);
    iterations += solved.iterations;
  }
  if (!solved.usable) {
    est.message = "the solver failed: " + solved.message;
    return est;
  }
  // A full solve (cold, or a warm frame the one step did not settle) may have ended in a
  // wrong basin: with 002's spin-axis-dependent coefficients (eq 3-5) the cost is discontinuous
  // where cos φ is undefined, the spin having no part ⊥ the horizontal velocity; the fit can
  // slide there and trade the spin along the flight for the drag. When the solution is near
  // that set, a second start with the spin of eq (32) from the whole window; the lower cost wins.
  const Eigen::Vector3d w_sol = x0.tail<3>();
  Eigen::Vector3d u_h(x0[3], x0[4], 0.0);
  u_h = u_h.norm() > 1e-6 ? Eigen::Vector3d(u_h.normalized()) : Eigen::Vector3d::UnitX();
  const bool near_undefined_axis =
      dynamicsConstants(model_.flight).spin_axis_dependent &&
      (w_sol - w_sol.dot(u_h) * u_h).norm() < config_.second_start_below;
  if (config_.estimate_spin && config_.second_start && full_solve && !has_bounce &&
      near_undefined_axis) {
    Eigen::Vector3d w_alt;
    if (spinFromWindow(obs, model_, &w_alt) &&
        (w_alt - x0.tail<3>()).norm() > config_.second_start_distance) {
      State9 x_alt = x0;
      x_alt.tail<3>() = w_alt;
      WindowFlow alt(model_, config_.max_step);
      Eigen::Matrix3d alt_info = Eigen::Matrix3d::Zero();
      const Solved s = solveWindow(model_, config_, obs, has_bounce, &x_alt, &alt, &alt_info,
                                   config_.max_iterations);
      iterations += s.iterations;
      if (s.usable && s.cost < solved.cost) {
        x0 = x_alt;
        cache = alt;
        prior_info = alt_info;
        solved = s;
      }
    }
  }
  const State9 sol = x0;
  // Gauss-Newton covariance at t₀: (Σ JᵢᵀJᵢ/σ² + prior)⁻¹, then Φ P₀ Φᵀ at the last sample.
  Matrix9 H = Matrix9::Zero();
  double ss = 0.0;
  for (size_t i = 0; i < obs.size(); ++i) {
    H += cache.jacobian(i).transpose() * cache.jacobian(i);
    ss += (cache.position(i) - obs.p[i]).squaredNorm();
  }
  H /= config_.noise_sigma * config_.noise_sigma;
  Matrix9 Phi = cache.lastPhi();
  if (config_.estimate_spin && !has_bounce)
    singularAxisInformation(model_, config_, obs, sol, prior_info, &H, &Phi);
  Matrix9 P0 = Matrix9::Zero();
  Matrix9 K = Matrix9::Zero();  // the posterior under the fit's prior, (H + Λ_r)⁻¹
  if (config_.estimate_spin) {
    const Matrix9 H_data = H;
    H.bottomRightCorner<3, 3>() += prior_info;
    K = H.ldlt().solve(Matrix9::Identity());
    P0 = K;
    const Eigen::Matrix3d pop = populationCovariance(config_);
    if (config_.population_covariance && pop.allFinite()) {
      // The MAP under the fit's prior Λ_r is a shrinkage estimator; its error covariance over
      // the noise and a spin population of covariance Σ_p (with the prior's mean) is the
      // sandwich K (H + Λ_r Σ_p Λ_r) K (= K when Σ_p = Λ_r⁻¹): the along-velocity prior
      // σ∥ holds that component at the mean, its error is the population's spread there.
      Matrix9 M = H_data;
      M.bottomRightCorner<3, 3>() += prior_info * pop * prior_info;
      P0 = K * M * K;
      P0 = 0.5 * (P0 + P0.transpose());
    }
  } else {
    P0.topLeftCorner<6, 6>() =
        H.topLeftCorner<6, 6>().ldlt().solve(Eigen::Matrix<double, 6, 6>::Identity());
  }
  posterior_ = SpinPosterior();
  if (config_.estimate_spin) {
    posterior_.spin = sol.tail<3>();
    posterior_.covariance = K.bottomRightCorner<3, 3>();
    posterior_.prior_information = prior_info;
    posterior_.prior_mean = config_.spin_prior;
    posterior_.noise_sigma = config_.noise_sigma;
  }
  est.cov = Phi * P0 * Phi.transpose();
  est.has_cov = est.cov.allFinite();
  est.state = fromState9(cache.lastState(), obs.t.back());
  est.iterations = iterations;
  est.rms = std::sqrt(ss / obs.size());
  est.ok = est.state.p.allFinite() && est.state.v.allFinite() && est.state.w.allFinite();
  if (!est.ok) {
    est.message = "the fit diverged";
    return est;
  }
  posterior_.valid = config_.estimate_spin && posterior_.covariance.allFinite();
  has_prev_ = true;
  prev_t0_ = t0;
  prev_x0_ = sol;
  return est;
}

TrajectoryEstimate fitTrajectory(const Observations& obs, const physics::Model& model,
                                 const TrajectoryFitConfig& config) {
  TrajectoryFitter f(model, config);
  return f.fit(obs);
}

}  // namespace estimation
}  // namespace topspin
