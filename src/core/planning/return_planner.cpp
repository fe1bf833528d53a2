#include "topspin/planning/return_planner.h"

#include <cmath>
#include <limits>
#include <stdexcept>

#include "topspin/estimation/plausibility.h"
#include "topspin/physics/propagator.h"

namespace topspin {
namespace planning {

namespace {

constexpr double kHuge = 1e3;  ///< half-size of the open surface plane [m]
constexpr double kPenalty = 1e4;  ///< residual of a command that returns nothing [-]

/// Orthonormal tangents of a unit normal n: t1 horizontal (ẑ × n), t2 = n × t1.
void tangents(const Eigen::Vector3d& n, Eigen::Vector3d* t1, Eigen::Vector3d* t2) {
  Eigen::Vector3d a = Eigen::Vector3d::UnitZ().cross(n);
  if (a.norm() < 1e-6) a = Eigen::Vector3d::UnitY().cross(n);
  *t1 = a.normalized();
  *t2 = n.cross(*t1);
}

using Vec5 = Eigen::Matrix<double, 5, 1>;
using Vec6 = Eigen::Matrix<double, 6, 1>;

/// The 5 unknowns x = (α, β, s_n, s_1, s_2) of one candidate and its 6 residuals.
struct ReturnResidual {
  static constexpr int kUnknowns = 5, kResiduals = 6;
  const ReturnPlanner* planner = nullptr;
  physics::BallState ball;
  ReturnTarget target;
  double crossing_z = 0.0;  ///< requested centre height at x = 0 above the surface [m]
  double surface_z = 0.0;
  double tangential_weight = 0.0;
  int* flights = nullptr;  ///< counts every return flown
  /// The return of the lowest-cost command flown so far (plan() reuses it for the solved
  /// command instead of flying it again).
  mutable ReturnFlight best_flight;
  mutable Vec5 best_x = Vec5::Constant(std::numeric_limits<double>::quiet_NaN());
  mutable double best_cost = std::numeric_limits<double>::infinity();

  rebound::RacketPose pose(const double* x) const {
    rebound::RacketPose r;
    r.normal = planner->normalFromAngles(x[0], x[1]);
    Eigen::Vector3d t1, t2;
    tangents(r.normal, &t1, &t2);
    r.velocity = x[2] * r.normal + x[3] * t1 + x[4] * t2;
    return r;
  }

  /// The 6 residuals; false (with large residuals, so that a trial step there is rejected)
  /// when the command misses the ball or the return never crosses the net plane and lands.
  bool residuals(const double* x, double* f) const {
    for (int k = 0; k < 6; ++k) f[k] = kPenalty;
    ReturnFlight fl;
    ++*flights;
    try {
      fl = planner->flyReturn(ball, pose(x));
    } catch (const std::invalid_argument&) {
      return false;  // the face moves away faster than the ball: not a hit
    }
    if (!fl.lands || !fl.crosses_net_plane) return false;
    constexpr double kCm = 0.01;
    f[0] = (fl.landing.x() - target.landing.x()) / kCm;
    f[1] = (fl.landing.y() - target.landing.y()) / kCm;
    f[2] = (fl.net_plane_height - crossing_z) / kCm;
    if (target.has_spin) {
      for (int k = 0; k < 3; ++k) f[3 + k] = (fl.outgoing.w[k] - target.spin[k]) / target.spin_sigma;
    } else {
      f[3] = tangential_weight * x[3];
      f[4] = tangential_weight * x[4];
      f[5] = 0.0;
    }
    double cost = 0.0;
    for (int k = 0; k < 6; ++k) {
      if (!std::isfinite(f[k])) {
        for (int j = 0; j < 6; ++j) f[j] = kPenalty;
        return false;
      }
      cost += 0.5 * f[k] * f[k];
    }
    if (cost < best_cost) {
      best_cost = cost;
      best_flight = fl;
      best_x = Eigen::Map<const Vec5>(x);
    }
    return true;
  }

  /// The flight of command x when it is the best one flown (no new flight), else nullptr.
  const ReturnFlight* flown(const Vec5& x) const { return best_x == x ? &best_flight : nullptr; }
};

/// The square sub-problem of a return without a spin request: x = (α, β, s_n) with the face's
/// tangential speed zero, residuals landing (2) and net-plane crossing (1). Its root is the
/// minimum of the full problem (cost 0: the tangential residuals vanish with s_1 = s_2 = 0),
/// reached by Newton-like steps on a square, well-conditioned system instead of
/// Levenberg-Marquardt crawling along the weakly weighted tangential directions.
struct NormalResidual {
  static constexpr int kUnknowns = 3, kResiduals = 3;
  const ReturnResidual* full;
  bool residuals(const double* x, double* f) const {
    const double x5[5] = {x[0], x[1], x[2], 0.0, 0.0};
    double f6[6];
    const bool ok = full->residuals(x5, f6);
    for (int k = 0; k < 3; ++k) f[k] = f6[k];
    return ok;
  }
};

/// Forward-difference Jacobian of fn (backward where the forward point is not a return) at x
/// with residuals f: steps of 0.1 mrad for the angles and 1 mm/s for the face speeds.
template <class Fn>
bool jacobian(const Fn& fn, const Eigen::Matrix<double, Fn::kUnknowns, 1>& x,
              const Eigen::Matrix<double, Fn::kResiduals, 1>& f,
              Eigen::Matrix<double, Fn::kResiduals, Fn::kUnknowns>* J) {
  const double steps[5] = {1e-4, 1e-4, 1e-3, 1e-3, 1e-3};
  for (int j = 0; j < Fn::kUnknowns; ++j) {
    Eigen::Matrix<double, Fn::kUnknowns, 1> xp = x;
    double h = steps[j];
    xp[j] += h;
    Eigen::Matrix<double, Fn::kResiduals, 1> fp;
    if (!fn.residuals(xp.data(), fp.data())) {
      h = -h;
      xp[j] = x[j] + h;
      if (!fn.residuals(xp.data(), fp.data())) return false;
    }
    J->col(j) = (fp - f) / h;
  }
  return true;
}

/// Levenberg-Marquardt with Broyden's rank-1 ("good") Jacobian update
/// J <- J + (Δf - J Δx) Δxᵀ / (Δxᵀ Δx) after each accepted step (Broyden 1965; Dennis & Schnabel
/// 1996, ch. 8): one return flown per step instead of one per unknown and one. The
/// forward-difference Jacobian is taken at the start and again whenever a step fails with an
/// updated one. Stops when the step no longer lowers the cost by 1e-6 of itself, the step is
/// below 1e-9 of x, the cost is below `cost_threshold`, or after `max_steps` steps. False when
/// x is not a return.
template <class Fn>
bool solveBroyden(const Fn& fn, int max_steps, double cost_threshold,
                  Eigen::Matrix<double, Fn::kUnknowns, 1>* x) {
  constexpr int N = Fn::kUnknowns, M = Fn::kResiduals;
  using VecN = Eigen::Matrix<double, N, 1>;
  using VecM = Eigen::Matrix<double, M, 1>;
  VecM f;
  Eigen::Matrix<double, M, N> J;
  if (!fn.residuals(x->data(), f.data()) || !jacobian(fn, *x, f, &J)) return false;
  bool fresh = true;  // J is a finite-difference Jacobian at *x
  double cost = 0.5 * f.squaredNorm();
  double lambda = 1e-4;
  for (int step = 0; step < max_steps && cost > cost_threshold; ++step) {
    const Eigen::Matrix<double, N, N> JtJ = J.transpose() * J;
    Eigen::Matrix<double, N, N> A = JtJ;
    for (int k = 0; k < N; ++k) A(k, k) += lambda * std::max(JtJ(k, k), 1e-9);
    const VecN dx = -A.ldlt().solve(J.transpose() * f);
    if (!dx.allFinite()) return false;
    const bool tiny = dx.norm() < 1e-9 * (x->norm() + 1e-9);
    const VecN x_new = *x + dx;
    VecM f_new = VecM::Constant(kPenalty);
    const bool ok = !tiny && fn.residuals(x_new.data(), f_new.data());
    const double cost_new = ok ? 0.5 * f_new.squaredNorm() : std::numeric_limits<double>::infinity();
    // A stall is trusted only on a true Jacobian: with an updated one it may be the update's.
    const bool stalled = tiny || !(cost_new < cost) || cost - cost_new < 1e-6 * cost;
    if (stalled && fresh && (tiny || cost_new < cost)) {
      if (cost_new < cost) {
        *x = x_new;
        cost = cost_new;
      }
      break;
    }
    if (!stalled) {
      J += ((f_new - f) - J * dx) * dx.transpose() / dx.squaredNorm();
      *x = x_new;
      f = f_new;
      cost = cost_new;
      fresh = false;
      lambda = std::max(lambda / 3, 1e-9);
    } else if (!fresh) {
      if (cost_new < cost) {
        *x = x_new;
        f = f_new;
        cost = cost_new;
      }
      // The updated Jacobian misled the step: take a true one here and try again.
      if (!jacobian(fn, *x, f, &J)) return false;
      fresh = true;
    } else {
      lambda *= 8;
      if (lambda > 1e8) break;
    }
  }
  return true;
}

}  // namespace

std::string validate(const PlannerConfig& c) {
  const std::string racket = rebound::validate(c.racket);
  if (!racket.empty()) return racket;
  if (!(c.limits.max_speed > 0) || !std::isfinite(c.limits.max_speed))
    return "limits.max_speed must be a finite number > 0 [m/s]";
  if (!(c.limits.max_tilt > 0) || c.limits.max_tilt > M_PI / 2)
    return "limits.max_tilt must be in (0, pi/2] [rad]";
  if (!c.limits.nominal_normal.allFinite() || c.limits.nominal_normal.norm() < 1e-9)
    return "limits.nominal_normal must be a finite non-zero vector";
  if (c.crossing_heights.empty()) return "crossing_heights must name at least one height";
  for (double h : c.crossing_heights)
    if (!std::isfinite(h) || h < 0 || h > 3) return "crossing_heights must be in [0, 3] m";
  if (c.max_iterations < 1 || c.max_iterations > 1000) return "max_iterations must be in [1, 1000]";
  if (!(c.landing_tolerance > 0) || !std::isfinite(c.landing_tolerance))
    return "landing_tolerance must be > 0 [m]";
  if (!(c.dt > 0) || c.dt > 0.05) return "dt must be in (0, 0.05] s";
  if (!(c.tangential_weight >= 0) || !std::isfinite(c.tangential_weight))
    return "tangential_weight must be >= 0";
  if (!(c.racket_angle_sigma >= 0) || !std::isfinite(c.racket_angle_sigma) ||
      !(c.racket_speed_sigma >= 0) || !std::isfinite(c.racket_speed_sigma))
    return "racket_angle_sigma and racket_speed_sigma must be finite and >= 0";
  return "";
}

std::string validate(const ReturnTarget& t, const physics::TableGeometry& table) {
  if (!t.landing.allFinite()) return "target landing must be finite";
  if (t.landing.x() <= 0 || t.landing.x() > table.halfLength() ||
      std::abs(t.landing.y()) > table.halfWidth())
    return "target landing must lie on the opponent's half (0 < x <= " +
           std::to_string(table.halfLength()) + ", |y| <= " + std::to_string(table.halfWidth()) +
           ")";
  if (!std::isfinite(t.net_clearance) || t.net_clearance < 0 || t.net_clearance > 2)
    return "target net_clearance must be in [0, 2] m";
  if (t.has_spin) {
    if (!t.spin.allFinite() || t.spin.norm() > 1000) return "target spin must be finite, |w| <= 1000 rad/s";
    if (!(t.spin_sigma > 0) || !std::isfinite(t.spin_sigma)) return "target spin_sigma must be > 0";
  }
  return "";
}

namespace {

/// The return flies over an unbounded surface plane without a net so that the landing and the
/// net-plane height are smooth functions of the command; plan() checks the real table.
physics::Model openPlane(physics::Model m) {
  m.table.length = 2 * kHuge;
  m.table.width = 2 * kHuge;
  m.table.net = false;
  return m;
}

}  // namespace

ReturnPlanner::ReturnPlanner(const physics::Model& model, const PlannerConfig& config)
    : model_(model), open_model_(openPlane(model)), real_(model_), open_(open_model_),
      config_(config) {
  const std::string bad = validate(config);
  if (!bad.empty()) throw std::invalid_argument("return planner: " + bad);
  config_.racket.radius = model.flight.ball.radius;
  const Eigen::Vector3d e1 = config.limits.nominal_normal.normalized();
  Eigen::Vector3d e2 = Eigen::Vector3d::UnitZ().cross(e1);
  if (e2.norm() < 1e-6) e2 = Eigen::Vector3d::UnitY().cross(e1);
  e2.normalize();
  nominal_frame_.col(0) = e1;
  nominal_frame_.col(1) = e2;
  nominal_frame_.col(2) = e1.cross(e2);
}

Eigen::Vector3d ReturnPlanner::normalFromAngles(double yaw, double pitch) const {
  return std::cos(pitch) * (std::cos(yaw) * nominal_frame_.col(0) +
                            std::sin(yaw) * nominal_frame_.col(1)) +
         std::sin(pitch) * nominal_frame_.col(2);
}

ReturnFlight ReturnPlanner::flyReturn(const physics::BallState& ball,
                                      const rebound::RacketPose& racket) const {
  const rebound::ReboundResult r = rebound::racketRebound(config_.racket, ball.v, ball.w, racket);
  ReturnFlight out;
  out.outgoing = ball;
  out.outgoing.v = r.v;
  out.outgoing.w = r.w;
  // Two legs over the open plane: to the net plane x = 0 (its height), then on to the surface.
  physics::FlyOptions opt;
  opt.dt = config_.dt;
  opt.horizon = 3.0;
  opt.max_bounces = 1;
  opt.record = false;
  opt.hit_plane.axis = physics::HitPlane::Axis::kX;
  opt.hit_plane.value = 0.0;  // the net plane, crossed in the direction of travel
  opt.hit_plane.enabled = true;
  opt.stop_at_hit = true;
  const physics::Propagator& propagator = open_;
  const double surface = model_.table.surface_z;
  physics::FlightResult leg = propagator.fly(out.outgoing, opt);
  const physics::Event* crossing = leg.hit();
  if (crossing) {
    out.crosses_net_plane = true;
    out.net_plane_height = crossing->before.p.z() - surface;
    opt.hit_plane.enabled = false;
    opt.horizon = 3.0 - (crossing->before.t - ball.t);
    if (opt.horizon <= 0) return out;
    leg = propagator.fly(crossing->before, opt);
  }
  if (const physics::Event* bounce = leg.firstBounce()) {
    out.lands = true;
    out.landing = bounce->before.p.head<2>();
    out.landing_time = bounce->before.t;
  }
  return out;
}

ReturnPlan ReturnPlanner::plan(const physics::BallState& ball,
                               const Eigen::Matrix<double, 9, 9>& covariance,
                               const ReturnTarget& target) const {
  ReturnPlan best;
  best.incoming = ball;
  const std::string implausible = estimation::implausibleState(ball);
  if (!implausible.empty()) {
    best.reason = "the ball at contact: " + implausible;
    return best;
  }
  if (!covariance.allFinite()) {
    best.reason = "the ball covariance is not finite";
    return best;
  }
  const std::string bad = validate(target, model_.table);
  if (!bad.empty()) {
    best.reason = bad;
    return best;
  }
  const double r = model_.flight.ball.radius;
  // Centre height just clearing the net (the surface on a netless table).
  const double net_top = model_.table.netTop() - model_.table.surface_z + r;
  const double g = model_.flight.gravity;
  std::string last_reason = "no candidate crossing height was tried";
  double best_spread = std::numeric_limits<double>::infinity();
  for (double h_cfg : config_.crossing_heights) {
    const double h = std::max(h_cfg, target.net_clearance);
    ++best.candidates;
    ReturnResidual fn;
    fn.planner = this;
    fn.ball = ball;
    fn.target = target;
    fn.crossing_z = net_top + h;
    fn.surface_z = model_.table.surface_z;
    fn.tangential_weight = config_.tangential_weight;
    fn.flights = &best.flights;
    // Start: a drag-free parabola from the contact through (x = 0, net top + h) to the
    // landing, and the face normal along the impulse it needs (restitution law guess).
    const Eigen::Vector2d p0 = ball.p.head<2>();
    const Eigen::Vector2d d = target.landing - p0;
    const double D = d.norm();
    if (!(d.x() > 0) || D < 0.1) {
      last_reason = "the target is not ahead of the contact point along +x";
      continue;
    }
    const double Dn = -p0.x() / d.x() * D;  // distance to the net plane along the path
    const double z0 = ball.p.z() - model_.table.surface_z;
    // z0 + a s - b s^2 = z(s): at s = D the surface (r), at s = Dn the crossing height.
    Eigen::Matrix2d A;
    A << D, -D * D, Dn, -Dn * Dn;
    const Eigen::Vector2d ab = A.fullPivLu().solve(Eigen::Vector2d(r - z0, net_top + h - z0));
    if (!(ab(1) > 0) || !ab.allFinite()) {
      last_reason = "no arc through the crossing height reaches the target";
      continue;
    }
    const double vh = std::sqrt(g / (2 * ab(1)));
    Eigen::Vector3d v_des(vh * d.x() / D, vh * d.y() / D, ab(0) * vh);
    v_des *= 1.15;  // drag: a return needs more speed than the vacuum arc
    Eigen::Vector3d n = v_des - ball.v;
    n.normalize();
    const double e = config_.racket.law == rebound::RacketLaw::kLinear ? std::abs(config_.racket.a_n)
                     : config_.racket.law == rebound::RacketLaw::kConstant ? config_.racket.c_n
                                                                         : config_.racket.restitution;
    const double s = (v_des.dot(n) + e * ball.v.dot(n)) / (1 + e);
    Eigen::Matrix<double, 5, 1> x;
    x << std::atan2(n.dot(nominal_frame_.col(1)), n.dot(nominal_frame_.col(0))),
        std::asin(std::max(-1.0, std::min(1.0, n.dot(nominal_frame_.col(2))))), s, 0.0, 0.0;
    // Residuals are in cm: stop when every one is below ~0.1 mm (cost ½ Σ r² < 1e-4).
    // A Broyden step costs one flight: the first candidate may take 3 x max_iterations. Once
    // one candidate is feasible, the others only compete on spread: they get a third of it.
    const int budget = (best.feasible ? 1 : 3) * config_.max_iterations;
    // The square problem in (α, β, s_n): its root is the full problem's minimum without a
    // spin request. With one, the 6 residuals are a least-squares problem in all 5 unknowns,
    // solved from that root.
    Eigen::Vector3d x3 = x.head<3>();
    bool solved = solveBroyden(NormalResidual{&fn}, budget, 1e-4, &x3);
    if (solved) x << x3, 0.0, 0.0;
    if (solved && target.has_spin) solved = solveBroyden(fn, budget, 1e-4, &x);
    if (!solved) {
      last_reason = "the start command does not return the ball (it misses the face or never lands)";
      continue;
    }
    ReturnPlan cand;
    cand.incoming = ball;
    cand.racket = fn.pose(x.data());
    ReturnFlight fl;
    if (const ReturnFlight* cached = fn.flown(x)) {
      fl = *cached;
    } else {
      try {
        ++best.flights;
        fl = flyReturn(ball, cand.racket);
      } catch (const std::invalid_argument& err) {
        last_reason = std::string("the solved command does not hit the ball: ") + err.what();
        continue;
      }
    }
    if (!fl.lands) {
      last_reason = "the solved return never comes down";
      continue;
    }
    cand.outgoing = fl.outgoing;
    cand.landing = fl.landing;
    cand.landing_time = fl.landing_time;
    cand.net_height_above_top = fl.net_plane_height - net_top;
    cand.racket_position = ball.p - r * cand.racket.normal;
    const double miss = (fl.landing - target.landing).norm();
    const double tilt = std::acos(std::max(-1.0, std::min(1.0, cand.racket.normal.dot(nominal_frame_.col(0)))));
    if (miss > config_.landing_tolerance) {
      last_reason = "the solver could not reach the target (miss " + std::to_string(miss) + " m)";
      continue;
    }
    if (cand.racket.velocity.norm() > config_.limits.max_speed) {
      last_reason = "the return needs a racket speed of " + std::to_string(cand.racket.velocity.norm()) +
                    " m/s, above limits.max_speed";
      continue;
    }
    if (tilt > config_.limits.max_tilt) {
      last_reason = "the return needs a face tilt of " + std::to_string(tilt) +
                    " rad from the nominal normal, above limits.max_tilt";
      continue;
    }
    if (cand.net_height_above_top < target.net_clearance) {
      last_reason = "the return crosses the net plane below the requested clearance";
      continue;
    }
    // The real table: the first event of the return must be the bounce on the opponent's half.
    physics::FlyOptions opt;
    opt.dt = config_.dt;
    opt.horizon = 3.0;
    opt.max_bounces = 1;
    opt.record = false;
    opt.hit_plane.enabled = false;
    const physics::FlightResult real = real_.fly(cand.outgoing, opt);
    best.flights += 2;
    if (real.events.empty() || real.events.front().type != physics::EventType::kTableBounce ||
        real.events.front().before.p.x() <= 0) {
      last_reason = "the return does not land on the opponent's half of the real table";
      continue;
    }
    // Landing spread: J Σ Jᵀ over the ball's (p, v, ω) at contact (forward differences, the
    // racket command held), plus the racket's execution noise when configured.
    Eigen::Matrix<double, 2, 9> J;
    const double steps[9] = {1e-4, 1e-4, 1e-4, 1e-3, 1e-3, 1e-3, 0.1, 0.1, 0.1};
    bool ok = true;
    // A shift of the contact point along the surface shifts the whole return with it.
    J.col(0) << 1.0, 0.0;
    J.col(1) << 0.0, 1.0;
    for (int j = 2; j < 9 && ok; ++j) {
      physics::BallState b = ball;
      if (j < 3) b.p[j] += steps[j];
      else if (j < 6) b.v[j - 3] += steps[j];
      else b.w[j - 6] += steps[j];
      try {
        ++best.flights;
        const ReturnFlight fj = flyReturn(b, cand.racket);
        ok = fj.lands;
        J.col(j) = (fj.landing - fl.landing) / steps[j];
      } catch (const std::invalid_argument&) {
        ok = false;
      }
    }
    if (!ok) {
      last_reason = "the return's landing is not differentiable at the plan (a grazing hit)";
      continue;
    }
    cand.landing_covariance = J * covariance * J.transpose();
    if (config_.racket_angle_sigma > 0 || config_.racket_speed_sigma > 0) {
      // The execution error of rebound::perturbRacket: two tilts of the face, three velocity
      // offsets, each independent with its σ.
      const double sig[5] = {config_.racket_angle_sigma, config_.racket_angle_sigma,
                             config_.racket_speed_sigma, config_.racket_speed_sigma,
                             config_.racket_speed_sigma};
      const double h = 1e-4;
      for (int j = 0; j < 5 && ok; ++j) {
        if (sig[j] <= 0) continue;
        Eigen::Vector3d dv = Eigen::Vector3d::Zero();
        if (j >= 2) dv[j - 2] = h;
        const rebound::RacketPose pj =
            rebound::perturbRacket(cand.racket, j == 0 ? h : 0.0, j == 1 ? h : 0.0, dv);
        try {
          ++best.flights;
          const ReturnFlight fj = flyReturn(ball, pj);
          ok = fj.lands;
          const Eigen::Vector2d dj = (fj.landing - fl.landing) / h * sig[j];
          cand.landing_covariance += dj * dj.transpose();
        } catch (const std::invalid_argument&) {
          ok = false;
        }
      }
      if (!ok) {
        last_reason = "the return's landing is not differentiable in the racket's execution error";
        continue;
      }
    }
    const double spread = cand.landing_covariance.trace();
    ++best.feasible_candidates;
    if (spread < best_spread) {
      best_spread = spread;
      const int tried = best.candidates, feasible = best.feasible_candidates;
      const int flights = best.flights;
      best = cand;
      best.candidates = tried;
      best.feasible_candidates = feasible;
      best.flights = flights;
      best.feasible = true;
    }
  }
  if (!best.feasible) best.reason = last_reason;
  return best;
}

}  // namespace planning
}  // namespace topspin
