/// @file One event locator on doubles (issue 18): the first crossing of a plane by the ball
/// centre within one stretch of flow, bracketed by the cubic Hermite interpolant of the surface
/// function (its values and rates at the stretch's ends: no model evaluations), narrowed by
/// bisection of the interpolant and finished by Newton on the true flow. physics::Propagator
/// (table, net, floor and hitting-plane events) and estimation::locateBounce (the estimators'
/// flows: flowWithBounces, with the saltation matrix at the contact) both locate with it.
#pragma once

#include <algorithm>
#include <cmath>

#include <Eigen/Core>

namespace topspin {
namespace physics {

/// An event surface g(p) = a·p - b of the ball centre, crossed when g goes from > 0 to <= 0.
struct EventSurface {
  Eigen::Vector3d a = Eigen::Vector3d::UnitZ();
  double b = 0.0;
  double value(const Eigen::Vector3d& p) const { return a.dot(p) - b; }
  double rate(const Eigen::Vector3d& v) const { return a.dot(v); }  ///< dg/dt [m/s]
};

/// The ball centre at one end of a stretch: position [m] and velocity [m/s].
struct EventPoint {
  Eigen::Vector3d p, v;
};

/// First τ in (0, h] where the cubic Hermite interpolant of g between s0 and s1 (h apart)
/// becomes <= 0; returns a bracket [lo, hi] [s] with g(lo) > 0 >= g(hi) of the interpolant, or
/// false if none (g(s0) <= 0 counts as none: only crossings into g <= 0 are events).
bool hermiteBracket(const EventSurface& f, const EventPoint& s0, const EventPoint& s1, double h,
                    double* lo, double* hi);

/// The interpolant's root in [lo, hi] (a bracket from hermiteBracket, or [0, h]) by 14 bisections
/// (< 1e-4 of h, no model evaluations): the start of Newton [s].
double hermiteRoot(const EventSurface& f, const EventPoint& s0, const EventPoint& s1, double h,
                   double lo, double hi);

/// What newtonEvent found.
template <typename State>
struct LocatedEvent {
  bool converged = false;  ///< the last Newton step was <= tol
  double tau = 0.0;        ///< the event time after the stretch's start, last step applied [s]
  double step = 0.0;       ///< that last Newton step [s]: `state` lies at tau + step
  State state{};           ///< the flow at the last iterate (tau + step)
  double g = 0.0;          ///< g at `state` [m]
};

/// Newton on the true flow from tau0 (hermiteRoot): g(τ) = a·p(τ) - b, g'(τ) = a·v(τ), where
/// `at(τ)` is the flow's state τ after the stretch's start and `point(state)` its EventPoint.
/// Converged when a step is <= tol [s] (quadratic convergence: two or three evaluations of
/// `at`); at most 12 iterations, τ kept in [0, h]. The caller applies the last step to `state`
/// (to first order, or by evaluating `at(tau)` again).
template <typename State, typename At, typename Point>
LocatedEvent<State> newtonEvent(const EventSurface& f, double tau0, double h, double tol,
                                const At& at, const Point& point) {
  LocatedEvent<State> r;
  double tau = tau0;
  State s = at(tau);
  for (int it = 0; it < 12; ++it) {
    const EventPoint e = point(s);
    const double rate = f.rate(e.v);
    if (std::abs(rate) < 1e-12) break;
    const double step = f.value(e.p) / rate;  // Newton step [s]
    if (std::abs(step) <= tol) {
      r.converged = true;
      r.step = step;
      tau -= step;
      break;
    }
    tau = std::min(std::max(tau - step, 0.0), h);
    s = at(tau);
  }
  r.tau = tau;
  r.state = s;
  r.g = f.value(point(s).p);
  return r;
}

}  // namespace physics
}  // namespace topspin
