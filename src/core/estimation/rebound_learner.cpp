#include "topspin/estimation/rebound_learner.h"

#include <cmath>
#include <cstdio>

#include <Eigen/Dense>
#include <ceres/ceres.h>

namespace topspin {
namespace rebound {

std::string validate(const LearnerConfig& c) {
  if (c.min_samples < 1) return "min_samples must be >= 1";
  if (c.max_samples < c.min_samples) return "max_samples must be >= min_samples";
  if (!(c.prior_weight >= 0 && std::isfinite(c.prior_weight))) return "prior_weight must be >= 0";
  if (!(c.residual_sigma > 0 && std::isfinite(c.residual_sigma)))
    return "residual_sigma must be > 0";
  if (!(c.residual_gate_chi2 > 0 && std::isfinite(c.residual_gate_chi2)))
    return "residual_gate_chi2 must be > 0";
  return "";
}

ReboundLearner::ReboundLearner(const ReboundParams& prior, const LearnerConfig& config)
    : prior_(prior), config_(config) {}

bool ReboundLearner::add(const BounceSample& s) {
  if (!(std::isfinite(s.t) && s.v_in.allFinite() && s.w_in.allFinite() && s.v_out.allFinite() &&
        s.w_out.allFinite()) ||
      s.v_in.z() >= 0.0 || s.v_out.z() <= 0.0) {
    ++refused_other_;
    return false;
  }
  // 000 eq (13): v_zout = -e v_zin, so one bounce's apparent e must be physical.
  const double e = -s.v_out.z() / s.v_in.z();
  if (!(e >= kApparentRestitutionMin && e <= kApparentRestitutionMax)) {
    ++refused_restitution_;
    return false;
  }
  if (s.v_in.norm() > kMaxBounceSpeed || s.v_out.norm() > kMaxBounceSpeed) {
    ++refused_speed_;
    return false;
  }
  samples_.push_back(s);
  while (static_cast<int>(samples_.size()) > config_.max_samples) samples_.pop_front();
  return true;
}

double reboundRms(const ReboundParams& params, const std::deque<BounceSample>& samples) {
  if (samples.empty()) return 0.0;
  double sum = 0.0;
  for (const auto& s : samples)
    sum += (applyRebound(params, s.v_in, s.w_in).v - s.v_out).squaredNorm();
  return std::sqrt(sum / (3.0 * samples.size()));
}

namespace {

/// Ridge least squares: min |A b - y|^2 + λ Σ_j |A_j|^2 (b_j - b0_j)^2, λ = weight, so a column
/// the data do not excite (e.g. no spin) keeps its prior value b0 while the scaling of each
/// column (m/s against rad/s) does not bias the others.
Eigen::VectorXd ridge(const Eigen::MatrixXd& A, const Eigen::VectorXd& y,
                      const Eigen::VectorXd& b0, double weight) {
  Eigen::VectorXd d = A.colwise().squaredNorm().transpose();
  d = d.cwiseMax(1e-12);
  const Eigen::MatrixXd N = A.transpose() * A + Eigen::MatrixXd(weight * d.asDiagonal());
  return N.ldlt().solve(A.transpose() * y + weight * d.cwiseProduct(b0));
}

/// Residual of the friction model for one sample, parameters [e, μ].
struct FrictionResidual {
  FrictionResidual(const ReboundParams& base, const BounceSample& s) : base_(base), s_(s) {}
  bool operator()(const double* const x, double* residual) const {
    ReboundParams p = base_;
    p.restitution = x[0];
    p.friction = x[1];
    const Eigen::Vector3d d = applyRebound(p, s_.v_in, s_.w_in).v - s_.v_out;
    residual[0] = d.x();
    residual[1] = d.y();
    residual[2] = d.z();
    return true;
  }
  ReboundParams base_;
  BounceSample s_;
};

}  // namespace

ReboundParams ReboundLearner::fitLinearZhang(const Samples& samples_) const {
  // 001 eq (20): v_xout = [v_xin ω_yin] b1, v_yout = [v_yin ω_xin] b2, v_zout = v_zin b3,
  // ω_xout = [v_yin ω_xin] b4, ω_yout = [v_xin ω_yin] b5, ω_zout = ω_zin b6.
  ReboundParams p = prior_;
  const int n = static_cast<int>(samples_.size());
  Eigen::MatrixXd Ax(n, 2), Ay(n, 2), Az(n, 1), Awz(n, 1);
  Eigen::VectorXd vx(n), vy(n), vz(n), wx(n), wy(n), wz(n);
  for (int i = 0; i < n; ++i) {
    const BounceSample& s = samples_[i];
    Ax.row(i) << s.v_in.x(), s.w_in.y();
    Ay.row(i) << s.v_in.y(), s.w_in.x();
    Az(i, 0) = s.v_in.z();
    Awz(i, 0) = s.w_in.z();
    vx(i) = s.v_out.x();
    vy(i) = s.v_out.y();
    vz(i) = s.v_out.z();
    wx(i) = s.w_out.x();
    wy(i) = s.w_out.y();
    wz(i) = s.w_out.z();
  }
  const double lw = config_.prior_weight;
  p.b1 = ridge(Ax, vx, prior_.b1, lw);
  p.b2 = ridge(Ay, vy, prior_.b2, lw);
  p.b3 = ridge(Az, vz, Eigen::VectorXd::Constant(1, prior_.b3), lw)(0);
  if (config_.fit_spin_rows) {
    // Only the samples whose emergent spin was measured constrain b4, b5, b6.
    std::vector<int> rows;
    for (int i = 0; i < n; ++i)
      if (samples_[i].spin_out_valid) rows.push_back(i);
    if (static_cast<int>(rows.size()) >= config_.min_samples) {
      const int m = static_cast<int>(rows.size());
      Eigen::MatrixXd By(m, 2), Bx(m, 2), Bz(m, 1);
      Eigen::VectorXd ox(m), oy(m), oz(m);
      for (int k = 0; k < m; ++k) {
        By.row(k) = Ay.row(rows[k]);
        Bx.row(k) = Ax.row(rows[k]);
        Bz.row(k) = Awz.row(rows[k]);
        ox(k) = wx(rows[k]);
        oy(k) = wy(rows[k]);
        oz(k) = wz(rows[k]);
      }
      p.b4 = ridge(By, ox, prior_.b4, lw);
      p.b5 = ridge(Bx, oy, prior_.b5, lw);
      p.b6 = ridge(Bz, oz, Eigen::VectorXd::Constant(1, prior_.b6), lw)(0);
    }
  }
  return p;
}

ReboundParams ReboundLearner::fitLinearChen(const Samples& samples_) const {
  // 000 eq (36)-(37): v_out = k v_in + c per axis.
  ReboundParams p = prior_;
  const int n = static_cast<int>(samples_.size());
  double* k[3] = {&p.kx, &p.ky, &p.kz};
  double* c[3] = {&p.cx, &p.cy, &p.cz};
  for (int axis = 0; axis < 3; ++axis) {
    Eigen::MatrixXd A(n, 2);
    Eigen::VectorXd y(n);
    for (int i = 0; i < n; ++i) {
      A.row(i) << samples_[i].v_in(axis), 1.0;
      y(i) = samples_[i].v_out(axis);
    }
    const Eigen::VectorXd b = ridge(A, y, Eigen::Vector2d(*k[axis], *c[axis]), config_.prior_weight);
    *k[axis] = b(0);
    *c[axis] = b(1);
  }
  return p;
}

ReboundParams ReboundLearner::fitFriction(const Samples& samples_) const {
  // e and μ of the friction model (000 eq (13), (22)-(28) / sliding-rolling), robust least
  // squares on the emergent velocity. μ is unobservable when every bounce rolls: it stays put.
  double x[2] = {prior_.restitution, prior_.friction};
  ceres::Problem problem;
  for (const auto& s : samples_) {
    auto* cost = new ceres::NumericDiffCostFunction<FrictionResidual, ceres::CENTRAL, 3, 2>(
        new FrictionResidual(prior_, s));
    problem.AddResidualBlock(cost, new ceres::HuberLoss(0.3), x);
  }
  problem.SetParameterLowerBound(x, 0, 0.05);
  problem.SetParameterUpperBound(x, 0, 1.2);
  problem.SetParameterLowerBound(x, 1, 0.0);
  problem.SetParameterUpperBound(x, 1, 2.0);
  ceres::Solver::Options options;
  options.max_num_iterations = 50;
  options.linear_solver_type = ceres::DENSE_QR;
  options.logging_type = ceres::SILENT;
  ceres::Solver::Summary summary;
  ceres::Solve(options, &problem, &summary);
  ReboundParams p = prior_;
  if (summary.IsSolutionUsable()) {
    p.restitution = x[0];
    p.friction = x[1];
  }
  return p;
}

ReboundParams ReboundLearner::fitOn(const Samples& samples) const {
  switch (prior_.kind) {
    case ReboundKind::kZhangLinear:
      return fitLinearZhang(samples);
    case ReboundKind::kChenLinear:
      return fitLinearChen(samples);
    case ReboundKind::kChenFriction:
    case ReboundKind::kSlidingRolling:
      break;
  }
  return fitFriction(samples);
}

double ReboundLearner::chi2(const ReboundParams& params, const BounceSample& s) const {
  const Eigen::Vector3d d = applyRebound(params, s.v_in, s.w_in).v - s.v_out;
  return d.squaredNorm() / (config_.residual_sigma * config_.residual_sigma);
}

std::string ReboundLearner::outsideBounds(const ReboundParams& p) {
  // The restitution each model implies: e itself, or the vertical gain of the linear models
  // (001 eq (20) v_zout = b3 v_zin; 000 eq (36)-(37) v_zout = k_z v_zin + c_z).
  double e = p.restitution;
  bool has_friction = true;
  if (p.kind == ReboundKind::kZhangLinear) e = -p.b3, has_friction = false;
  if (p.kind == ReboundKind::kChenLinear) e = -p.kz, has_friction = false;
  char text[160];
  if (!(e > kRestitutionMin + kBoundMargin && e < kRestitutionMax - kBoundMargin)) {
    std::snprintf(text, sizeof(text), "restitution %.4g not strictly inside [%.2f, %.2f]", e,
                  kRestitutionMin, kRestitutionMax);
    return text;
  }
  if (has_friction &&
      !(p.friction > kFrictionMin + kBoundMargin && p.friction < kFrictionMax - kBoundMargin)) {
    std::snprintf(text, sizeof(text), "friction %.4g not strictly inside [%.2f, %.2f]",
                  p.friction, kFrictionMin, kFrictionMax);
    return text;
  }
  return "";
}

ReboundFit ReboundLearner::fit() const {
  ReboundFit out;
  out.params = prior_;
  // Residual test: fit (robustly) to every stored bounce, leave out those whose residual fails
  // the chi-square gate against that fit, refit to the rest; twice, so one gross outlier that
  // pulled the first fit cannot keep a consistent bounce out.
  Samples consistent = samples_;
  ReboundParams fitted = prior_;
  bool have_fit = false;
  for (int round = 0; round < 3; ++round) {
    if (static_cast<int>(consistent.size()) < config_.min_samples) break;
    fitted = fitOn(consistent);
    have_fit = true;
    Samples kept;
    for (const BounceSample& s : samples_)
      if (chi2(fitted, s) <= config_.residual_gate_chi2) kept.push_back(s);
    if (kept.size() == consistent.size()) break;
    consistent = kept;
    have_fit = false;
  }
  if (!have_fit && static_cast<int>(consistent.size()) >= config_.min_samples) {
    fitted = fitOn(consistent);
    have_fit = true;
  }
  const int left_out = static_cast<int>(samples_.size() - consistent.size());
  out.samples = static_cast<int>(consistent.size());
  out.rejected = refused_restitution_ + refused_speed_ + refused_other_ + left_out;
  std::string note;
  auto addNote = [&note](int n, const std::string& what) {
    if (n > 0) note += (note.empty() ? "" : ", ") + std::to_string(n) + " " + what;
  };
  addNote(refused_restitution_, "with impossible restitution");
  addNote(refused_speed_, "too fast");
  addNote(refused_other_, "non-finite or not into the table");
  char gate[80];
  std::snprintf(gate, sizeof(gate), "failing the residual test (chi2 > %.4g)",
                config_.residual_gate_chi2);
  addNote(left_out, gate);
  if (!note.empty()) note = "rejected: " + note;
  if (have_fit) {
    const std::string bounds = outsideBounds(fitted);
    if (bounds.empty()) {
      out.params = fitted;
      out.learnt = true;
    } else {
      note += std::string(note.empty() ? "" : "; ") + "fit " + bounds + ": prior kept";
    }
  } else if (!samples_.empty() || out.rejected > 0) {
    note += std::string(note.empty() ? "" : "; ") + std::to_string(out.samples) + " of " +
            std::to_string(config_.min_samples) + " consistent bounces: prior kept";
  }
  out.note = note;
  out.rms_residual = reboundRms(out.params, consistent);
  return out;
}

}  // namespace rebound
}  // namespace topspin
