#include "topspin/physics/racket.h"

#include <cmath>
#include <stdexcept>

#include <ceres/ceres.h>
#include <Eigen/Geometry>

#include "topspin/io/numeric_table.h"

namespace topspin {
namespace rebound {

const char* toString(RacketLaw law) {
  switch (law) {
    case RacketLaw::kFriction:
      return "friction";
    case RacketLaw::kSpeedRestitution:
      return "speed_restitution";
    case RacketLaw::kLinear:
      return "linear";
    case RacketLaw::kConstant:
      return "constant";
  }
  return "?";
}

std::vector<RacketLaw> racketLaws() {
  return {RacketLaw::kFriction, RacketLaw::kSpeedRestitution, RacketLaw::kLinear,
          RacketLaw::kConstant};
}

bool parseRacketLaw(const std::string& s, RacketLaw* law) {
  for (RacketLaw l : racketLaws()) {
    if (s == toString(l)) {
      *law = l;
      return true;
    }
  }
  return false;
}

std::vector<std::string> parameterNames(RacketLaw law) {
  switch (law) {
    case RacketLaw::kFriction:
      return {"restitution", "friction"};
    case RacketLaw::kSpeedRestitution:
      return {"restitution", "restitution_slope", "friction"};
    case RacketLaw::kLinear:
      return {"a_vv", "a_vw", "a_n", "a_wv", "a_ww", "a_wn"};
    case RacketLaw::kConstant:
      return {"c_t", "c_n", "c_w"};
  }
  return {};
}

std::vector<double> params(const RacketParams& p) {
  switch (p.law) {
    case RacketLaw::kFriction:
      return {p.restitution, p.friction};
    case RacketLaw::kSpeedRestitution:
      return {p.restitution, p.restitution_slope, p.friction};
    case RacketLaw::kLinear:
      return {p.a_vv, p.a_vw, p.a_n, p.a_wv, p.a_ww, p.a_wn};
    case RacketLaw::kConstant:
      return {p.c_t, p.c_n, p.c_w};
  }
  return {};
}

void setParams(const std::vector<double>& x, RacketParams* p) {
  if (x.size() != parameterNames(p->law).size())
    throw std::invalid_argument(std::string("racket law ") + toString(p->law) + " takes " +
                                std::to_string(parameterNames(p->law).size()) +
                                " parameters, got " + std::to_string(x.size()));
  switch (p->law) {
    case RacketLaw::kFriction:
      p->restitution = x[0];
      p->friction = x[1];
      break;
    case RacketLaw::kSpeedRestitution:
      p->restitution = x[0];
      p->restitution_slope = x[1];
      p->friction = x[2];
      break;
    case RacketLaw::kLinear:
      p->a_vv = x[0];
      p->a_vw = x[1];
      p->a_n = x[2];
      p->a_wv = x[3];
      p->a_ww = x[4];
      p->a_wn = x[5];
      break;
    case RacketLaw::kConstant:
      p->c_t = x[0];
      p->c_n = x[1];
      p->c_w = x[2];
      break;
  }
}

std::string validate(const RacketParams& p) {
  if (!std::isfinite(p.radius) || p.radius <= 0) return "racket.radius must be a finite number > 0";
  for (double x : params(p))
    if (!std::isfinite(x)) return std::string("racket law ") + toString(p.law) + ": a parameter is not finite";
  if (!std::isfinite(p.speed_ref) || p.speed_ref <= 0) return "racket.speed_ref must be > 0";
  if (p.law == RacketLaw::kFriction || p.law == RacketLaw::kSpeedRestitution) {
    if (p.restitution < 0 || p.restitution > 1.2) return "racket.restitution must be in [0, 1.2]";
    if (p.friction < 0) return "racket.friction must be >= 0";
  }
  if (p.law == RacketLaw::kConstant && (p.c_n < 0 || p.c_n > 1.2))
    return "racket.c_n must be in [0, 1.2]";
  return "";
}

ReboundResult applyRacketLaw(const RacketParams& p, const Eigen::Vector3d& u,
                             const Eigen::Vector3d& w) {
  ReboundParams table;
  table.radius = p.radius;
  switch (p.law) {
    case RacketLaw::kFriction:
    case RacketLaw::kSpeedRestitution: {
      // 000 eq (22)-(28) through the impulse form (thin shell, κ = 2/3); the restitution of
      // the speed law is evaluated at this impact's normal speed.
      table.kind = ReboundKind::kSlidingRolling;
      table.inertia_factor = 2.0 / 3.0;
      table.friction = p.friction;
      table.restitution = p.restitution;
      if (p.law == RacketLaw::kSpeedRestitution)
        table.restitution = p.restitution + p.restitution_slope * (std::abs(u.z()) - p.speed_ref);
      table.restitution_slope = 0.0;
      return applyRebound(table, u, w);
    }
    case RacketLaw::kLinear:
      // 001 eq (20), isotropic about the normal (header).
      table.kind = ReboundKind::kZhangLinear;
      table.b1 = Eigen::Vector2d(p.a_vv, p.a_vw);
      table.b2 = Eigen::Vector2d(p.a_vv, -p.a_vw);
      table.b3 = p.a_n;
      table.b4 = Eigen::Vector2d(-p.a_wv, p.a_ww);
      table.b5 = Eigen::Vector2d(p.a_wv, p.a_ww);
      table.b6 = p.a_wn;
      return applyRebound(table, u, w);
    case RacketLaw::kConstant: {
      ReboundResult out;
      out.v = Eigen::Vector3d(p.c_t * u.x(), p.c_t * u.y(), -p.c_n * u.z());
      out.w = p.c_w * w;
      return out;
    }
  }
  throw std::logic_error("unknown racket law");
}

Eigen::Matrix3d racketFrame(const Eigen::Vector3d& normal) {
  const double n = normal.norm();
  if (!std::isfinite(n) || n < 1e-9)
    throw std::invalid_argument("racket normal must be a finite non-zero vector");
  return Eigen::Quaterniond::FromTwoVectors(normal / n, Eigen::Vector3d::UnitZ())
      .toRotationMatrix();
}

RacketPose perturbRacket(const RacketPose& racket, double about_t1, double about_t2,
                         const Eigen::Vector3d& dv) {
  const Eigen::Vector3d n = racket.normal.normalized();
  Eigen::Vector3d a = Eigen::Vector3d::UnitZ().cross(n);
  if (a.norm() < 1e-6) a = Eigen::Vector3d::UnitY().cross(n);
  const Eigen::Vector3d t1 = a.normalized(), t2 = n.cross(t1);
  RacketPose out;
  out.normal = (Eigen::AngleAxisd(about_t1, t1) * Eigen::AngleAxisd(about_t2, t2) * n).normalized();
  out.velocity = racket.velocity + dv;
  return out;
}

ReboundResult racketRebound(const RacketParams& p, const Eigen::Vector3d& v_in,
                            const Eigen::Vector3d& w_in, const RacketPose& racket) {
  if (!v_in.allFinite() || !w_in.allFinite() || !racket.velocity.allFinite())
    throw std::invalid_argument("racket rebound: non-finite ball or racket velocity");
  const Eigen::Matrix3d R = racketFrame(racket.normal);
  const Eigen::Vector3d u = R * (v_in - racket.velocity);
  if (u.z() >= 0.0)
    throw std::invalid_argument("racket rebound: the ball does not approach the racket face");
  ReboundResult out = applyRacketLaw(p, u, R * w_in);
  out.v = R.transpose() * out.v + racket.velocity;
  out.w = R.transpose() * out.w;
  return out;
}

std::vector<RacketBounce> readRacketBounces(const std::string& path) {
  const std::vector<std::string> cols = {
      "spin_before_x", "spin_before_y", "spin_before_z", "spin_after_x", "spin_after_y",
      "spin_after_z",  "v_in_x",        "v_in_y",        "v_in_z",       "v_out_x",
      "v_out_y",       "v_out_z"};
  const io::NumericTable table = io::readNumericTable(path, cols);
  std::vector<int> idx;
  for (const std::string& c : cols) idx.push_back(table.column(c));
  std::vector<RacketBounce> out;
  for (size_t i = 0; i < table.rows.size(); ++i) {
    const std::vector<double>& r = table.rows[i];
    auto vec = [&](int k) { return Eigen::Vector3d(r[idx[k]], r[idx[k + 1]], r[idx[k + 2]]); };
    RacketBounce b{vec(6), vec(0), vec(9), vec(3)};
    if (b.v_in.z() >= 0.0)
      throw std::runtime_error(path + ":" + std::to_string(table.lines[i]) +
                               ": v_in_z must be < 0 (the ball approaches the face along -z)");
    out.push_back(b);
  }
  if (out.empty()) throw std::runtime_error(path + ": no bounces");
  return out;
}

RacketScore scoreRacket(const RacketParams& p, const std::vector<RacketBounce>& data) {
  RacketScore s;
  double sv = 0.0, sw = 0.0;
  for (const RacketBounce& b : data) {
    const ReboundResult r = applyRacketLaw(p, b.v_in, b.w_in);
    sv += (r.v - b.v_out).squaredNorm();
    sw += (r.w - b.w_out).squaredNorm();
  }
  s.bounces = data.size();
  if (!data.empty()) {
    s.velocity_rms = std::sqrt(sv / data.size());
    s.spin_rms = std::sqrt(sw / data.size());
  }
  return s;
}

namespace {

/// Residuals of one bounce: (v' - v_out) / σ_v, (ω' - ω_out) r / σ_v (6 values).
struct BounceResidual {
  const RacketBounce* bounce;
  RacketParams base;
  double sigma_v;
  bool operator()(double const* const* x, double* residual) const {
    RacketParams p = base;
    const size_t n = parameterNames(p.law).size();
    setParams(std::vector<double>(x[0], x[0] + n), &p);
    const ReboundResult r = applyRacketLaw(p, bounce->v_in, bounce->w_in);
    for (int k = 0; k < 3; ++k) {
      residual[k] = (r.v[k] - bounce->v_out[k]) / sigma_v;
      residual[3 + k] = (r.w[k] - bounce->w_out[k]) * p.radius / sigma_v;
    }
    return true;
  }
};

}  // namespace

RacketFit fitRacketLaw(RacketLaw law, const std::vector<RacketBounce>& train, double sigma_v) {
  if (train.empty()) throw std::invalid_argument("racket fit: no training bounces");
  if (!(sigma_v > 0) || !std::isfinite(sigma_v))
    throw std::invalid_argument("racket fit: velocity sigma must be > 0");
  RacketFit fit;
  fit.params.law = law;
  std::vector<double> x = params(fit.params);
  const int n = static_cast<int>(x.size());
  ceres::Problem problem;
  for (const RacketBounce& b : train) {
    auto* cost = new ceres::DynamicNumericDiffCostFunction<BounceResidual, ceres::CENTRAL>(
        new BounceResidual{&b, fit.params, sigma_v});
    cost->AddParameterBlock(n);
    cost->SetNumResiduals(6);
    problem.AddResidualBlock(cost, new ceres::HuberLoss(3.0), x.data());
  }
  // Physical ranges of the friction laws (the sliding/rolling switch makes the cost flat
  // beyond them).
  if (law == RacketLaw::kFriction || law == RacketLaw::kSpeedRestitution) {
    problem.SetParameterLowerBound(x.data(), 0, 0.05);
    problem.SetParameterUpperBound(x.data(), 0, 1.2);
    const int mu = law == RacketLaw::kFriction ? 1 : 2;
    problem.SetParameterLowerBound(x.data(), mu, 0.0);
    problem.SetParameterUpperBound(x.data(), mu, 3.0);
  }
  ceres::Solver::Options options;
  options.max_num_iterations = 100;
  options.linear_solver_type = ceres::DENSE_QR;
  options.logging_type = ceres::SILENT;
  ceres::Solver::Summary summary;
  ceres::Solve(options, &problem, &summary);
  fit.converged = summary.IsSolutionUsable();
  fit.cost = summary.final_cost;
  setParams(x, &fit.params);
  const std::string bad = validate(fit.params);
  if (!fit.converged || !bad.empty())
    throw std::runtime_error(std::string("racket fit of law ") + toString(law) +
                             " failed: " + (bad.empty() ? summary.BriefReport() : bad));
  fit.train = scoreRacket(fit.params, train);
  return fit;
}

}  // namespace rebound
}  // namespace topspin
