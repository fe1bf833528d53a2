/// @file The estimators' flows of the flight law (physics/flight_law.h): on doubles for the
/// prediction and on ceres::Jet for the Jacobians through RK4 (the EKF, the predictor's
/// covariance and the Ceres trajectory fit), with table bounces and their saltation matrices.
#pragma once

#include <cmath>

#include <Eigen/Core>

#include "topspin/physics/flight_law.h"
#include "topspin/physics/model.h"
#include "topspin/physics/types.h"

namespace topspin {
namespace estimation {

/// The flight model's coefficients (physics/flight_law.h), whose equations every flow here
/// evaluates, on doubles or on ceres::Jet.
using DynamicsConstants = physics::FlightCoefficients<double>;

inline DynamicsConstants dynamicsConstants(const physics::FlightParams& flight) {
  return physics::flightCoefficients(flight);
}

using physics::Vec3;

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

/// The table contact on the flow from x over `duration` [s] (xn = flow(c, x, duration,
/// max_step), which ends below the contact height surface + r after x descended from at or
/// above it): its time *tau after x [s], located by physics' event locator
/// (physics/event_locator.h: Hermite bracket, bisection, Newton on the flow to
/// FlyOptions::event_tol), the one physics::Propagator locates its events with. False when the
/// ball meets the contact height outside the table's outline (no bounce).
bool locateBounce(const physics::Model& model, const DynamicsConstants& c, const State9& x,
                  const State9& xn, double duration, double max_step, double* tau);

/// Flow over `duration` [s] with table bounces: when the ball reaches the contact height
/// (surface + r) descending over the table, the contact time is located (locateBounce), the
/// rebound is applied and the flow continues. F (optional) is the state transition matrix including the
/// saltation at each bounce. Returns the number of bounces through *bounces (optional).
State9 flowWithBounces(const physics::Model& model, const DynamicsConstants& c, const State9& x,
                       double duration, double max_step, Matrix9* F = nullptr,
                       int* bounces = nullptr);

}  // namespace estimation
}  // namespace topspin
