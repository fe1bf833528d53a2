#include "topspin/estimation/flight_dynamics.h"

#include <algorithm>
#include <cmath>

#include <ceres/jet.h>

#include "topspin/physics/event_locator.h"
#include "topspin/physics/propagator.h"
#include "topspin/physics/rebound_law.h"

namespace topspin {
namespace estimation {

State9 toState9(const physics::BallState& s) {
  State9 x;
  x << s.p, s.v, s.w;
  return x;
}

physics::BallState fromState9(const State9& x, double t) {
  physics::BallState s;
  s.t = t;
  s.p = x.segment<3>(0);
  s.v = x.segment<3>(3);
  s.w = x.segment<3>(6);
  return s;
}

State9 stateDerivative(const DynamicsConstants& c, const State9& x) {
  State9 d;
  const Eigen::Vector3d v = x.segment<3>(3), w = x.segment<3>(6);
  d << v, physics::acceleration<double, double>(c, v, w), physics::spinRate<double, double>(c, w);
  return d;
}

State9 flow(const DynamicsConstants& c, const State9& x, double duration, double max_step,
            Matrix9* F) {
  const int steps = std::max(1, static_cast<int>(std::ceil(duration / max_step - 1e-9)));
  const double h = duration / steps;
  if (duration <= 0.0) {
    if (F) F->setIdentity();
    return x;
  }
  if (!F) {
    Vec3<double> p = x.segment<3>(0), v = x.segment<3>(3), w = x.segment<3>(6);
    for (int i = 0; i < steps; ++i) physics::rk4Step<double, double>(c, &p, &v, &w, h);
    State9 out;
    out << p, v, w;
    return out;
  }
  // Forward-mode differentiation over (v₀, ω₀) only: the flight does not depend on p, so
  // ∂x/∂p₀ = [I; 0; 0] and six derivative directions suffice.
  using J = ceres::Jet<double, 6>;
  Vec3<J> p, v, w;
  for (int i = 0; i < 3; ++i) {
    p[i] = J(x[i]);
    v[i] = J(x[3 + i], i);
    w[i] = J(x[6 + i], 3 + i);
  }
  for (int i = 0; i < steps; ++i) physics::rk4Step<J, double>(c, &p, &v, &w, h);
  State9 out;
  F->setZero();
  F->topLeftCorner<3, 3>().setIdentity();
  for (int i = 0; i < 3; ++i) {
    out[i] = p[i].a;
    out[3 + i] = v[i].a;
    out[6 + i] = w[i].a;
    F->block<1, 6>(i, 3) = p[i].v.transpose();
    F->block<1, 6>(3 + i, 3) = v[i].v.transpose();
    F->block<1, 6>(6 + i, 3) = w[i].v.transpose();
  }
  return out;
}

Matrix9 bounceSaltation(const physics::Model& model, const DynamicsConstants& c,
                        const State9& incident, State9* emergent) {
  auto reset = [&](const State9& x) {
    const rebound::ReboundResult rr =
        rebound::applyRebound(model.rebound, x.segment<3>(3), x.segment<3>(6));
    State9 y = x;
    y.segment<3>(3) = rr.v;
    y.segment<3>(6) = rr.w;
    return y;
  };
  const State9 plus = reset(incident);
  *emergent = plus;
  // J = ∂(reset)/∂x by central differences over v and ω (p passes through).
  Matrix9 Jr = Matrix9::Identity();
  for (int k = 3; k < 9; ++k) {
    const double step = 1e-6 * std::max(1.0, std::abs(incident[k]));
    State9 a = incident, b = incident;
    a[k] += step;
    b[k] -= step;
    Jr.col(k) = (reset(a) - reset(b)) / (2.0 * step);
  }
  // Saltation for the event surface g(x) = p_z - (surface + r): n = e_z (p_z component).
  const State9 f_minus = stateDerivative(c, incident);
  const State9 f_plus = stateDerivative(c, plus);
  const double nf = f_minus[2];  // nᵀ f⁻ = v_z⁻ (< 0 at a bounce)
  Matrix9 S = Jr;
  if (std::abs(nf) > 1e-9) S.col(2) += (f_plus - Jr * f_minus) / nf;
  return S;
}

bool locateBounce(const physics::Model& model, const DynamicsConstants& c, const State9& x,
                  const State9& xn, double duration, double max_step, double* tau) {
  // The contact plane g = p_z - (surface + r), located by physics' event locator as the
  // Propagator's events are: Hermite bracket over the stretch, bisection, Newton on the flow.
  const physics::EventSurface g{Eigen::Vector3d::UnitZ(),
                                model.table.surface_z + model.flight.ball.radius};
  const physics::EventPoint e0{x.segment<3>(0), x.segment<3>(3)};
  const physics::EventPoint e1{xn.segment<3>(0), xn.segment<3>(3)};
  double lo = 0.0, hi = duration;
  // Starting within 1e-9 m below the plane (g(x) <= 0) is no bracket: the whole stretch is.
  if (!physics::hermiteBracket(g, e0, e1, duration, &lo, &hi)) lo = 0.0, hi = duration;
  const physics::LocatedEvent<State9> ev = physics::newtonEvent<State9>(
      g, physics::hermiteRoot(g, e0, e1, duration, lo, hi), duration,
      physics::FlyOptions().event_tol, [&](double t) { return flow(c, x, t, max_step); },
      [](const State9& y) { return physics::EventPoint{y.segment<3>(0), y.segment<3>(3)}; });
  *tau = ev.tau;
  return model.table.onSurface(ev.state[0], ev.state[1]);
}

State9 flowWithBounces(const physics::Model& model, const DynamicsConstants& c, const State9& x0,
                       double duration, double max_step, Matrix9* F, int* bounces) {
  const double contact_z = model.table.surface_z + model.flight.ball.radius;
  State9 x = x0;
  double left = duration;
  if (F) F->setIdentity();
  if (bounces) *bounces = 0;
  // 9x9 products as coefficient loops (lazyProduct): the blocked GEMM path is slower here.
  int pass_count = 0;
  auto chain = [&](const Matrix9& A) {
    if (pass_count == 0) {
      *F = A;
    } else {
      const Matrix9 prev = *F;
      *F = A.lazyProduct(prev);
    }
    ++pass_count;
  };
  for (int pass = 0; pass < 4; ++pass) {
    Matrix9 Fs;
    State9 xn = flow(c, x, left, max_step, F ? &Fs : nullptr);
    if (!(xn[2] < contact_z && x[2] >= contact_z - 1e-9 && x[5] < 0.0)) {
      if (F) chain(Fs);
      return xn;  // no descent through the contact height
    }
    double tau = 0.0;
    if (!locateBounce(model, c, x, xn, left, max_step, &tau)) {
      if (F) chain(Fs);
      return xn;  // passes the table's height outside the outline: no bounce
    }
    Matrix9 F1;
    const State9 xc = flow(c, x, tau, max_step, F ? &F1 : nullptr);
    State9 plus;
    const Matrix9 S = bounceSaltation(model, c, xc, &plus);
    plus[2] = contact_z;
    if (F) chain(S.lazyProduct(F1).eval());
    if (bounces) ++*bounces;
    x = plus;
    left -= tau;
    if (left <= 1e-12) return x;
  }
  return x;
}

}  // namespace estimation
}  // namespace topspin
