#include "topspin/physics/propagator.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "topspin/physics/event_locator.h"

namespace topspin {
namespace physics {

const char* toString(EventType type) {
  switch (type) {
    case EventType::kTableBounce:
      return "table_bounce";
    case EventType::kNet:
      return "net";
    case EventType::kFloor:
      return "floor";
    case EventType::kHitPlane:
      return "hit_plane";
    case EventType::kHorizon:
      return "horizon";
  }
  return "?";
}

const Event* FlightResult::firstBounce() const {
  for (const auto& e : events)
    if (e.type == EventType::kTableBounce) return &e;
  return nullptr;
}

const Event* FlightResult::hit() const {
  for (const auto& e : events)
    if (e.type == EventType::kHitPlane) return &e;
  return nullptr;
}

Propagator::Propagator(Model model)
    : model_(std::move(model)), coefficients_(flightCoefficients(model_.flight)) {}

Eigen::Vector3d Propagator::accel(const Eigen::Vector3d& v, const Eigen::Vector3d& w) const {
  return acceleration<double, double>(coefficients_, v, w);  // 000 eq (6) / 002 eq (1)
}

void Propagator::derivative(const BallState& s, Eigen::Vector3d* dp, Eigen::Vector3d* dv,
                            Eigen::Vector3d* dw) const {
  *dp = s.v;                                          // 000 eq (12)
  *dv = accel(s.v, s.w);                              // 000 eq (6)
  *dw = spinRate<double, double>(coefficients_, s.w);  // dω/dt = -λ ω
}

BallState Propagator::rk4Step(const BallState& s, double h) const {
  BallState out = s;
  out.t = s.t + h;
  physics::rk4Step<double, double>(coefficients_, &out.p, &out.v, &out.w, h);
  return out;
}

BallState Propagator::eulerStep(const BallState& s, double h) const {
  BallState out;
  out.t = s.t + h;
  out.p = s.p + s.v * h;                                   // 000 eq (34)
  out.v = s.v + accel(s.v, s.w) * h;                            // 000 eq (35)
  out.w = s.w + spinRate<double, double>(coefficients_, s.w) * h;
  return out;
}

namespace {

/// An event surface g(p) = a·p - b (physics/event_locator.h) and the event it is.
struct Surface {
  EventType type;
  EventSurface g;
};

}  // namespace

bool Propagator::advance(BallState* s, double h, const FlyOptions& options, int bounces,
                         Event* event) const {
  const BallState n = rk4Step(*s, h);
  const Model& m = model_;
  const double r = m.flight.ball.radius;

  Surface surfaces[4];
  int count = 0;
  surfaces[count++] = {EventType::kTableBounce, {Eigen::Vector3d::UnitZ(), m.table.surface_z + r}};
  surfaces[count++] = {EventType::kFloor, {Eigen::Vector3d::UnitZ(), m.table.floor_z + r}};
  // The net plane x = 0, from whichever side the ball is on (no event on a netless setup).
  if (m.table.net) {
    const double sx = s->p.x() >= 0.0 ? 1.0 : -1.0;
    surfaces[count++] = {EventType::kNet, {Eigen::Vector3d(sx, 0, 0), 0.0}};
  }
  const HitPlane& hp = options.hit_plane;
  if (hp.enabled) {
    if (hp.axis == HitPlane::Axis::kX) {
      const double side = s->p.x() >= hp.value ? 1.0 : -1.0;
      surfaces[count++] = {EventType::kHitPlane, {Eigen::Vector3d(side, 0, 0), side * hp.value}};
    } else if (bounces > 0) {
      surfaces[count++] = {EventType::kHitPlane, {Eigen::Vector3d::UnitZ(), hp.value}};
    }
  }

  double best_tau = std::numeric_limits<double>::infinity();
  BallState best_state;
  EventType best_type = EventType::kHorizon;
  const EventPoint e0{s->p, s->v}, e1{n.p, n.v};
  for (int k = 0; k < count; ++k) {
    const Surface& f = surfaces[k];
    double lo, hi;
    if (!hermiteBracket(f.g, e0, e1, h, &lo, &hi)) continue;
    if (lo >= best_tau) continue;
    // Cheap rejections before refining: a net-plane crossing well above the net, or a
    // table-plane crossing well outside the outline, is no event (margin covers one step).
    if (f.type == EventType::kNet || f.type == EventType::kTableBounce) {
      const double a = 0.5 * (lo + hi) / h;
      const Eigen::Vector3d pm = (1.0 - a) * s->p + a * n.p;
      const double margin = 0.05 + (n.p - s->p).norm();
      if (f.type == EventType::kNet && pm.z() > m.table.netTop() + r + margin)
        continue;
      if (f.type == EventType::kTableBounce &&
          (std::abs(pm.x()) > m.table.halfLength() + margin ||
           std::abs(pm.y()) > m.table.halfWidth() + margin))
        continue;
    }
    // Root of the Hermite interpolant by bisection (no model evaluations), then Newton on the
    // true RK4 sub-step from s (physics/event_locator.h).
    const LocatedEvent<BallState> ev = newtonEvent<BallState>(
        f.g, hermiteRoot(f.g, e0, e1, h, lo, hi), h, options.event_tol,
        [&](double tau) { return rk4Step(*s, tau); },
        [](const BallState& b) { return EventPoint{b.p, b.v}; });
    BallState shi = ev.state;
    if (ev.converged) {
      // Apply the last (tiny) step to first order: the error left is O(step^2).
      shi.t -= ev.step;
      shi.p -= ev.step * shi.v;
      shi.v -= ev.step * accel(shi.v, shi.w);
    } else if (std::abs(ev.g) > 1e-9) {
      continue;  // grazing: no clean crossing
    }
    hi = ev.tau;
    // Conditions that make a crossing a real event.
    if (f.type == EventType::kTableBounce &&
        !(m.table.onSurface(shi.p.x(), shi.p.y()) && shi.v.z() < 0.0))
      continue;
    if (f.type == EventType::kNet &&
        !(shi.p.z() < m.table.netTop() + r && std::abs(shi.p.y()) <= m.table.netHalfWidth()))
      continue;
    if (f.type == EventType::kHitPlane && hp.axis == HitPlane::Axis::kZ && shi.v.z() >= 0.0)
      continue;
    if (hi < best_tau) {
      best_tau = hi;
      best_state = shi;
      best_type = f.type;
    }
  }
  if (best_type == EventType::kHorizon) {
    *s = n;
    return false;
  }
  event->type = best_type;
  event->before = best_state;
  event->after = best_state;
  if (best_type == EventType::kTableBounce) {
    const rebound::ReboundResult rr =
        rebound::applyRebound(m.rebound, best_state.v, best_state.w);
    event->after.v = rr.v;
    event->after.w = rr.w;
    event->after.p.z() = m.table.surface_z + r;
  }
  *s = event->after;
  return true;
}

size_t stepBound(double span, double dt, size_t margin) {
  if (!std::isfinite(span) || !std::isfinite(dt) || dt <= 0.0 || span < 0.0) return 0;
  const double n = std::ceil(span / dt);
  if (!(n < static_cast<double>(kMaxSteps))) return 0;
  return static_cast<size_t>(n) + margin;
}

FlightResult Propagator::fly(const BallState& s0, const FlyOptions& options) const {
  FlightResult res;
  BallState s = s0;
  int bounces = 0;
  if (options.record) res.samples.push_back(s);
  const double t_end = s0.t + options.horizon;
  const size_t bound = stepBound(options.horizon, options.dt, 64 + 4 * options.max_bounces);
  for (size_t n = 0; n < bound && s.t < t_end - 1e-12; ++n) {
    const double h = std::min(options.dt, t_end - s.t);
    const double t_before = s.t;
    Event ev;
    const bool hit = advance(&s, h, options, bounces, &ev);
    if (!hit && !(s.t > t_before)) break;  // t + h == t: the time cannot advance
    if (options.record) res.samples.push_back(s);
    if (!hit) continue;
    res.events.push_back(ev);
    if (ev.type == EventType::kTableBounce) {
      if (++bounces >= options.max_bounces) break;
    } else if (ev.type == EventType::kHitPlane) {
      if (options.stop_at_hit) break;
    } else {
      break;  // net, floor: terminal
    }
  }
  res.final_state = s;
  return res;
}

FlightResult Propagator::flyEuler(const BallState& s0, const FlyOptions& options) const {
  // 000 Table I: steps 5-7, Euler at a fixed step; bounce when the ball reaches the table.
  FlightResult res;
  const Model& m = model_;
  const double r = m.flight.ball.radius;
  BallState s = s0;
  int bounces = 0;
  if (options.record) res.samples.push_back(s);
  const double t_end = s0.t + options.horizon;
  const HitPlane& hp = options.hit_plane;
  const size_t bound = stepBound(options.horizon, options.dt, 64);
  for (size_t steps = 0; steps < bound && s.t < t_end - 1e-12; ++steps) {
    BallState n = eulerStep(s, std::min(options.dt, t_end - s.t));
    if (!(n.t > s.t)) break;  // t + h == t: the time cannot advance
    Event ev;
    bool event = false;
    if (n.p.z() <= m.table.surface_z + r && n.v.z() < 0.0 && m.table.onSurface(n.p.x(), n.p.y())) {
      ev.type = EventType::kTableBounce;
      ev.before = n;
      const rebound::ReboundResult rr = rebound::applyRebound(m.rebound, n.v, n.w);
      n.v = rr.v;
      n.w = rr.w;
      ev.after = n;
      event = true;
    } else if (n.p.z() <= m.table.floor_z + r) {
      ev.type = EventType::kFloor;
      ev.before = ev.after = n;
      event = true;
    } else if (hp.enabled && hp.axis == HitPlane::Axis::kX &&
               (s.p.x() - hp.value) * (n.p.x() - hp.value) <= 0.0 && s.p.x() != hp.value) {
      // Linear interpolation to the plane between the two Euler points.
      const double a = (hp.value - s.p.x()) / (n.p.x() - s.p.x());
      ev.type = EventType::kHitPlane;
      ev.before.t = s.t + a * (n.t - s.t);
      ev.before.p = s.p + a * (n.p - s.p);
      ev.before.v = s.v + a * (n.v - s.v);
      ev.before.w = s.w + a * (n.w - s.w);
      ev.after = ev.before;
      event = true;
    } else if (hp.enabled && hp.axis == HitPlane::Axis::kZ && bounces > 0 &&
               s.p.z() > hp.value && n.p.z() <= hp.value) {
      ev.type = EventType::kHitPlane;
      ev.before = ev.after = n;
      event = true;
    }
    s = n;
    if (options.record) res.samples.push_back(s);
    if (!event) continue;
    res.events.push_back(ev);
    if (ev.type == EventType::kTableBounce) {
      if (++bounces >= options.max_bounces) break;
    } else if (ev.type != EventType::kHitPlane || options.stop_at_hit) {
      break;
    }
  }
  res.final_state = s;
  return res;
}

std::vector<BallState> Propagator::statesAt(const BallState& s0, const std::vector<double>& times,
                                            double dt) const {
  std::vector<BallState> out;
  out.reserve(times.size());
  FlyOptions options;
  options.hit_plane.enabled = false;
  BallState s = s0;
  int bounces = 0;
  bool terminal = false;
  for (double target : times) {
    const size_t bound = stepBound(target - s.t, dt, 64);
    for (size_t n = 0; !terminal && s.t < target - 1e-12; ++n) {
      if (n >= bound) {  // a meaningless span (not finite, or too many steps): stop here
        terminal = true;
        break;
      }
      const double t_before = s.t;
      Event ev;
      if (advance(&s, std::min(dt, target - s.t), options, bounces, &ev)) {
        if (ev.type == EventType::kTableBounce) {
          ++bounces;
        } else {
          terminal = true;
        }
      } else if (!(s.t > t_before)) {
        terminal = true;  // t + h == t: the time cannot advance
      }
    }
    BallState r = s;
    if (!terminal) r.t = target;
    out.push_back(r);
  }
  return out;
}

}  // namespace physics
}  // namespace topspin
