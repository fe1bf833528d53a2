#include "topspin/estimation/nakashima.h"

#include <cmath>

#include "topspin/estimation/flight_dynamics.h"
#include "topspin/estimation/polynomial_fit.h"

namespace topspin {
namespace estimation {

NakashimaEstimator::NakashimaEstimator(const physics::Model& model, const NakashimaConfig& config)
    : model_(model), prop_(model), config_(config) {}

bool NakashimaEstimator::addObservation(double t, const Eigen::Vector3d& p) {
  if (!std::isfinite(t) || !p.allFinite()) return false;
  if (!obs_.t.empty() && !(t > obs_.t.back())) return false;
  obs_.t.push_back(t);
  obs_.p.push_back(p);
  if (phase_ == 1) {
    // 002 eq (6)-(8): quadratic fit over samples 1..k, p_ini* = c₀ (at t = t₁).
    PolynomialFit fit;
    if (fitPolynomial(obs_, 2, obs_.t.front(), &fit)) {
      const bool settled = has_c0_ && (fit.p - p_ini_).norm() < config_.phase1_threshold;
      const double x0 = obs_.p.front().x() - config_.phase1_net_x;
      const bool crossed = (p.x() - config_.phase1_net_x) * x0 <= 0.0;  // rule (ii)
      p_ini_ = fit.p;
      c1_ = fit.v;  // eq (16): ṗ⁰_ini = c₁*
      has_c0_ = true;
      if ((settled || crossed) && static_cast<int>(obs_.size()) >= config_.min_phase1_samples)
        phase_ = 2;  // phase 2 runs from the next sample on (k > k₁)
    }
    return true;
  }
  if (phase_ == 2) {
    runPhase2();
    if (p.z() - model_.table.surface_z < config_.stop_height) phase_ = 3;  // p_z < 0.05 m
  }
  return true;
}

void NakashimaEstimator::forcePhase2() {
  if (phase_ == 1 && has_c0_) {
    phase_ = 2;
    runPhase2();
  }
}

Eigen::Vector3d NakashimaEstimator::spinOf(const Eigen::Matrix<double, 5, 1>& q) const {
  // eq (12): ω = R_Ball(ψ_ini) [0, ω̃_y, ω̃_z]ᵀ with ψ_ini from ṗ_ini (eq 10: ω ⊥ ṗ_xy).
  const Eigen::Vector3d v = q.head<3>() / config_.V;
  const double h = std::hypot(v.x(), v.y());
  const double c = h > 1e-9 ? v.x() / h : 1.0, s = h > 1e-9 ? v.y() / h : 0.0;
  const double wy = q[3] / config_.W, wz = q[4] / config_.W;
  return Eigen::Vector3d(-s * wy, c * wy, wz);
}

double NakashimaEstimator::cost(const Eigen::Matrix<double, 5, 1>& q) const {
  // eq (9): Euler at the sampling interval from p̂₁ = p_ini*, v̂₁ = ṗ_ini; eq (14): Σ‖p_i - p̂_i‖².
  physics::BallState s;
  s.p = p_ini_;
  s.v = q.head<3>() / config_.V;
  s.w = spinOf(q);
  double J = (obs_.p.front() - s.p).squaredNorm();
  for (size_t i = 1; i < obs_.size(); ++i) {
    const double dt = obs_.t[i] - obs_.t[i - 1];
    const Eigen::Vector3d a = prop_.accel(s.v, s.w);
    s.p += s.v * dt;
    s.v += a * dt;
    J += (obs_.p[i] - s.p).squaredNorm();
  }
  return J;
}

void NakashimaEstimator::runPhase2() {
  if (!has_q_) {
    // eq (15)-(16): q⁰₁ = [V c₁*, W ω̃⁰]
    q_.head<3>() = config_.V * c1_;
    q_.tail<2>() = config_.W * config_.spin0;
  }
  auto f = [this](const Eigen::VectorXd& q) {
    return cost(Eigen::Matrix<double, 5, 1>(q));
  };
  const NelderMeadResult r =
      nelderMead(f, Eigen::VectorXd(q_), Eigen::VectorXd(config_.simplex_step), config_.simplex);
  q_ = r.x;  // q⁰ₖ₊₁ = q*ₖ (eq 15)
  has_q_ = true;
  last_iterations_ = r.iterations;
}

physics::BallState NakashimaEstimator::initialState() const {
  physics::BallState s;
  s.t = obs_.t.empty() ? 0.0 : obs_.t.front();
  s.p = p_ini_;
  s.v = has_q_ ? Eigen::Vector3d(q_.head<3>() / config_.V) : c1_;
  s.w = has_q_ ? spinOf(q_) : Eigen::Vector3d::Zero();
  return s;
}

TrajectoryEstimate NakashimaEstimator::estimateAt(double t) const {
  TrajectoryEstimate est;
  if (!has_q_) {
    est.message = "phase 2 has not started (needs more samples)";
    return est;
  }
  const physics::BallState s0 = initialState();
  const DynamicsConstants c = dynamicsConstants(model_.flight);
  est.state = fromState9(flowWithBounces(model_, c, toState9(s0), t - s0.t, 0.005), t);
  est.iterations = last_iterations_;
  est.rms = std::sqrt(cost(q_) / std::max<size_t>(1, obs_.size()));
  est.ok = est.state.p.allFinite() && est.state.v.allFinite() && est.state.w.allFinite();
  if (!est.ok) est.message = "the simplex diverged";
  return est;
}

TrajectoryEstimate nakashimaEstimate(const Observations& obs, const physics::Model& model,
                                     const NakashimaConfig& config) {
  const std::string bad = obs.validate();
  if (!bad.empty()) {
    TrajectoryEstimate e;
    e.message = bad;
    return e;
  }
  if (obs.size() < 4) {
    TrajectoryEstimate e;
    e.message = "needs at least 4 samples";
    return e;
  }
  NakashimaEstimator est(model, config);
  for (size_t i = 0; i < obs.size(); ++i) est.addObservation(obs.t[i], obs.p[i]);
  if (!est.hasEstimate()) est.forcePhase2();
  return est.estimateAt(obs.t.back());
}

}  // namespace estimation
}  // namespace topspin
