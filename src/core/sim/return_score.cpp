#include "topspin/sim/return_score.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>
#include <stdexcept>

#include <Eigen/Geometry>

#include "topspin/io/json_number.h"
#include "topspin/physics/propagator.h"

namespace topspin {
namespace sim {

namespace {

double quantile(std::vector<double> v, double q) {
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<size_t>(q * v.size()))];
}

std::int64_t stampKey(double t) { return std::llround(t * 1e6); }

constexpr std::size_t kMaxCommands = 5000;  ///< commands kept (the oldest 1000 go beyond)

}  // namespace

std::string validate(const ReturnExecutionConfig& c) {
  if (!std::isfinite(c.lead) || c.lead < 0) return "lead must be finite and >= 0 [s]";
  if (!(c.match_window > 0) || !std::isfinite(c.match_window))
    return "match_window must be finite and > 0 [s]";
  if (!std::isfinite(c.angle_sigma) || c.angle_sigma < 0)
    return "angle_sigma must be finite and >= 0 [rad]";
  if (!std::isfinite(c.speed_sigma) || c.speed_sigma < 0)
    return "speed_sigma must be finite and >= 0 [m/s]";
  return "";
}

ReturnExecutor::ReturnExecutor(const physics::Model& world, const rebound::RacketParams& racket,
                               const ReturnExecutionConfig& config)
    : world_(world), racket_(racket), config_(config), rng_(config.seed) {
  std::string bad = validate(config);
  if (bad.empty()) bad = rebound::validate(racket);
  if (!bad.empty()) throw std::invalid_argument("return execution: " + bad);
  racket_.radius = world.flight.ball.radius;
}

void ReturnExecutor::addCommand(const ReturnCommandRecord& c) {
  commands_.push_back(c);
  if (commands_.size() > kMaxCommands) commands_.erase(commands_.begin(), commands_.begin() + 1000);
}

bool ReturnExecutor::execute(const physics::BallState& ball, rebound::RacketPose racket,
                             Eigen::Vector2d* landing) {
  std::normal_distribution<double> N(0.0, 1.0);
  if (config_.angle_sigma > 0 || config_.speed_sigma > 0) {
    const double a1 = config_.angle_sigma * N(rng_), a2 = config_.angle_sigma * N(rng_);
    const Eigen::Vector3d dv = config_.speed_sigma * Eigen::Vector3d(N(rng_), N(rng_), N(rng_));
    racket = rebound::perturbRacket(racket, a1, a2, dv);
  }
  rebound::ReboundResult r;
  try {
    r = rebound::racketRebound(racket_, ball.v, ball.w, racket);
  } catch (const std::invalid_argument&) {
    return false;  // the face misses the ball
  }
  physics::BallState out = ball;
  out.v = r.v;
  out.w = r.w;
  physics::FlyOptions opt;
  opt.dt = 0.005;
  opt.horizon = 3.0;
  opt.max_bounces = 1;
  opt.record = false;
  opt.hit_plane.enabled = false;
  const physics::FlightResult f = physics::Propagator(world_).fly(out, opt);
  if (f.events.empty() || f.events.front().type != physics::EventType::kTableBounce) return false;
  *landing = f.events.front().before.p.head<2>();
  return landing->x() > 0.0;
}

ReturnExecution ReturnExecutor::executeAtHit(const physics::BallState& hit) {
  ReturnExecution e;
  e.hit_time = hit.t;
  const ReturnCommandRecord* best = nullptr;
  for (const ReturnCommandRecord& c : commands_) {
    if (std::abs(c.hit_time - hit.t) > config_.match_window) continue;
    if (c.planned_at > hit.t - config_.lead) continue;
    if (!best || c.planned_at >= best->planned_at) best = &c;
  }
  if (!best) return e;
  e.commanded = true;
  e.command_stamp = best->planned_at;
  e.feasible = best->feasible;
  if (e.feasible) e.landed = execute(hit, best->racket, &e.landing);
  return e;
}

void ReturnScorer::addCommand(const ReturnCommandRecord& c) {
  if (std::isfinite(c.plan_time)) summary_.plan_times.push_back(c.plan_time);
  commands_[stampKey(c.planned_at)] = c;
  if (commands_.size() > kMaxCommands) commands_.erase(commands_.begin());
}

bool ReturnScorer::addExecution(const ReturnExecution& e) {
  ++summary_.shots;
  if (!e.commanded) return true;
  ++summary_.commanded;
  if (!e.feasible) return true;
  ++summary_.feasible;
  if (!e.landed) return true;
  ++summary_.landed;
  const auto it = commands_.find(stampKey(e.command_stamp));
  if (it == commands_.end()) return false;
  const ReturnCommandRecord& c = it->second;
  summary_.landing_errors.push_back((e.landing - c.target).norm());
  const Eigen::Vector2d d = e.landing - c.expected;
  const double det = c.covariance.determinant();
  if (det > 0 && std::isfinite(det)) {
    nees_sum_ += d.dot(c.covariance.inverse() * d);
    ++nees_count_;
    summary_.nees_mean = nees_sum_ / nees_count_;
  }
  return true;
}

std::string ReturnScoreSummary::jsonFields() const {
  std::ostringstream o;
  const bool any = shots > 0 && commanded > 0;
  o << "\"return_landing_error_median_m\": " << io::jsonNumber(quantile(landing_errors, 0.5))
    << ",\n  \"return_landing_error_p90_m\": " << io::jsonNumber(quantile(landing_errors, 0.9))
    << ",\n  \"returns_feasible\": " << io::jsonNumber(any ? double(feasible) / shots : NAN)
    << ",\n  \"returns_landed\": " << io::jsonNumber(any ? double(landed) / shots : NAN)
    << ",\n  \"return_landing_nees_mean\": " << io::jsonNumber(landing_errors.empty() ? NAN : nees_mean)
    << ",\n  \"plan_time_p99_s\": " << io::jsonNumber(quantile(plan_times, 0.99));
  return o.str();
}

std::string ReturnScoreSummary::table() const {
  char buf[512];
  std::snprintf(buf, sizeof(buf),
                "return planning: %d shots, %d commanded, %d feasible, %d landed on the far half; "
                "landing error median %.1f mm, p90 %.1f mm; NEES mean %.2f; plan time p99 %.3f ms\n",
                shots, commanded, feasible, landed, quantile(landing_errors, 0.5) * 1e3,
                quantile(landing_errors, 0.9) * 1e3, nees_mean, quantile(plan_times, 0.99) * 1e3);
  std::string out = buf;
  if (!landing_errors.empty()) {
    // Per shot, in the order of the hits: with 10 shots the p90 is the second-worst one.
    out += "  landing error per shot [mm]:";
    for (double e : landing_errors) {
      std::snprintf(buf, sizeof(buf), " %.0f", e * 1e3);
      out += buf;
    }
    out += "\n";
  }
  return out;
}

}  // namespace sim
}  // namespace topspin
