/// @file The flight model written once as a template, so that the same equations run on doubles
/// (prediction) and on ceres::Jet (Jacobians through RK4 for the EKF, the predictor's
/// covariance and the Ceres trajectory fit). Equals physics::Propagator::accel / rk4Step.
#pragma once

#include <cmath>

#include <Eigen/Core>

#include "topspin/physics/model.h"
#include "topspin/physics/types.h"

namespace topspin {
namespace estimation {

/// Constants of the flight model, hoisted out of the inner loop (as in physics::Propagator).
struct DynamicsConstants {
  double gravity = 9.81;     ///< effective g (buoyancy removed) [m/s^2]
  bool drag = true, magnus = true;
  bool spin_axis_dependent = false;  ///< 002 eq (3) coefficients
  double k_d = 0.0, k_m = 0.0;       ///< constant factors [1/m], [-]
  double drag_scale = 0.0;   ///< ρ S / 2m [1/m]   (002 eq 1)
  double lift_scale = 0.0;   ///< ρ V / m [-]     (002 eq 1)
  double a_D = 0, b_D = 0, a_M = 0, b_M = 0;
  double c_DS = 0.0;         ///< spin-dependent drag [-]: C_D += c_DS r|ω|/|u|
  double radius = 0.02;      ///< ball radius r [m] (spin parameter)
  double spin_decay = 0.0;   ///< λ [1/s]
  Eigen::Vector3d wind = Eigen::Vector3d::Zero();  ///< [m/s]
};

DynamicsConstants dynamicsConstants(const physics::FlightParams& flight);

template <typename T>
using Vec3 = Eigen::Matrix<T, 3, 1>;

/// cos φ of 002 eq (5) for air-relative velocity u and spin w (1 when undefined).
template <typename T>
T cosPhiT(const Vec3<T>& u, const Vec3<T>& w) {
  using std::sqrt;
  const T num = u.x() * w.y() - u.y() * w.x();
  const T den2 = num * num + (u.x() * u.x() + u.y() * u.y()) * w.z() * w.z();
  if (!(den2 > T(1e-24))) return T(1.0);
  return num / sqrt(den2);
}

/// Acceleration [m/s^2]: a = -g ẑ - k_d |u| u + k_m ω × u  (000 eq 6 / 002 eq 1, u = v - wind).
template <typename T>
Vec3<T> accelT(const DynamicsConstants& c, const Vec3<T>& v, const Vec3<T>& w) {
  using std::sqrt;
  const Vec3<T> u = v - c.wind.cast<T>();
  Vec3<T> a(T(0.0), T(0.0), T(-c.gravity));
  T k_d(c.k_d), k_m(c.k_m);
  if (c.spin_axis_dependent) {
    const T cp = cosPhiT<T>(u, w);
    T c_d = T(c.a_D) + T(c.b_D) * cp;  // 002 eq (3)
    if (c.c_DS != 0.0) {
      // + c_DS S, S = r|ω|/|u|; the 1e-30 floors keep it differentiable at ω = 0 and u = 0.
      c_d += T(c.c_DS * c.radius) * sqrt(w.squaredNorm() + T(1e-30)) /
             sqrt(u.squaredNorm() + T(1e-30));
    }
    k_d = T(c.drag_scale) * c_d;
    k_m = T(c.lift_scale) * (T(c.a_M) + T(c.b_M) * cp);
  }
  // |u| with a 1e-30 m^2/s^2 floor: differentiable at u = 0 (a filter may start at rest).
  if (c.drag) a -= k_d * sqrt(u.squaredNorm() + T(1e-30)) * u;
  if (c.magnus) a += k_m * w.cross(u);
  return a;
}

/// One classical RK4 step of size h on (p, v, ω) in place.
template <typename T>
void rk4StepT(const DynamicsConstants& c, Vec3<T>* p, Vec3<T>* v, Vec3<T>* w, double h) {
  const T hh(h), half(0.5 * h), sixth(h / 6.0), lam(-c.spin_decay);
  const Vec3<T> p0 = *p, v0 = *v, w0 = *w;
  const Vec3<T> dp1 = v0, dv1 = accelT<T>(c, v0, w0), dw1 = lam * w0;
  const Vec3<T> va = v0 + half * dv1, wa = w0 + half * dw1;
  const Vec3<T> dp2 = va, dv2 = accelT<T>(c, va, wa), dw2 = lam * wa;
  const Vec3<T> vb = v0 + half * dv2, wb = w0 + half * dw2;
  const Vec3<T> dp3 = vb, dv3 = accelT<T>(c, vb, wb), dw3 = lam * wb;
  const Vec3<T> vc = v0 + hh * dv3, wc = w0 + hh * dw3;
  const Vec3<T> dp4 = vc, dv4 = accelT<T>(c, vc, wc), dw4 = lam * wc;
  *p = p0 + sixth * (dp1 + T(2.0) * dp2 + T(2.0) * dp3 + dp4);
  *v = v0 + sixth * (dv1 + T(2.0) * dv2 + T(2.0) * dv3 + dv4);
  *w = w0 + sixth * (dw1 + T(2.0) * dw2 + T(2.0) * dw3 + dw4);
}

/// 9-D state [p, v, ω] and its 9x9 Jacobians.
using State9 = Eigen::Matrix<double, 9, 1>;
using Matrix9 = Eigen::Matrix<double, 9, 9>;

State9 toState9(const physics::BallState& s);
physics::BallState fromState9(const State9& x, double t);

/// Flow of the flight model over `duration` [s] in RK4 steps of at most `max_step` [s], no
/// events. Returns the end state; when F is given, also the state transition matrix ∂x(t+T)/∂x(t)
/// (forward-mode automatic differentiation through every RK4 stage).
State9 flow(const DynamicsConstants& c, const State9& x, double duration, double max_step,
            Matrix9* F = nullptr);

/// Time derivative f(x) of the 9-D state.
State9 stateDerivative(const DynamicsConstants& c, const State9& x);

/// Jacobian of the state reset at a table bounce (rebound applied to v, ω; p unchanged) by
/// central differences of rebound::applyRebound, and the saltation matrix that also accounts
/// for the perturbed contact time: S = J + (f⁺ - J f⁻) e_zᵀ / (e_zᵀ f⁻).
/// `incident` is the state at contact; *emergent receives the state after the reset.
Matrix9 bounceSaltation(const physics::Model& model, const DynamicsConstants& c,
                        const State9& incident, State9* emergent);

/// Flow over `duration` [s] with table bounces: when the ball reaches the contact height
/// (surface + r) descending over the table, the contact time is located (Newton), the rebound is
/// applied and the flow continues. F (optional) is the state transition matrix including the
/// saltation at each bounce. Returns the number of bounces through *bounces (optional).
State9 flowWithBounces(const physics::Model& model, const DynamicsConstants& c, const State9& x,
                       double duration, double max_step, Matrix9* F = nullptr,
                       int* bounces = nullptr);

}  // namespace estimation
}  // namespace topspin
