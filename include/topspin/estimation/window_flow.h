/// @file The modelled trajectory of a fit window through its observation times, with the
/// Jacobians ∂p(t_i)/∂x(t_0) of every sample, computed once per parameter value and shared by
/// all residuals. Until the first table crossing the tangents are carried continuously through
/// the RK4 stages (forward-mode differentiation, no 9x9 products); from a crossing on, per-frame
/// transition matrices with the bounce's saltation matrix are chained. A new frame evaluated at
/// the same x(t_0) (the warm start) only integrates the new interval.
#pragma once

#include <vector>

#include <ceres/jet.h>
#include <Eigen/Core>

#include "topspin/estimation/flight_dynamics.h"

namespace topspin {
namespace estimation {

class WindowFlow {
 public:
  WindowFlow() = default;
  WindowFlow(const physics::Model& model, double max_step)
      : c_(dynamicsConstants(model.flight)), max_step_(max_step),
        contact_z_(model.table.surface_z + model.flight.ball.radius) {}

  /// Evaluates the flow from x(t_0) = x0 through `times` (t_0 = times[0]); the Jacobians only
  /// when `jacobians`. Work done for an earlier call with the same x0 and the same leading
  /// times is kept.
  void ensure(const physics::Model& model, const std::vector<double>& times, const State9& x0,
              bool jacobians);
  size_t size() const { return p_.size(); }
  /// Position at times[i] [m].
  const Eigen::Vector3d& position(size_t i) const { return p_[i]; }
  /// ∂p(t_i)/∂x(t_0), columns over [p, v, ω].
  const Eigen::Matrix<double, 3, 9>& jacobian(size_t i) const { return J_[i]; }
  /// Table bounces of the modelled flight in the window so far.
  int bounces() const { return bounces_; }
  /// State at the last time and Φ(t_last, t_0).
  const State9& lastState() const { return x_last_; }
  const Matrix9& lastPhi() const { return Phi_last_; }

 private:
  using Jet6 = ceres::Jet<double, 6>;
  void restart(const std::vector<double>& times, const State9& x0, bool jacobians);
  void advance(const physics::Model& model, double dt, bool jacobians);

  DynamicsConstants c_;
  double max_step_ = 0.01;
  double contact_z_ = 0.0;
  bool valid_ = false, has_jacobians_ = false;
  int bounces_ = 0;
  bool chained_ = false;  ///< past the first table crossing: products of transition matrices
  State9 x0_ = State9::Zero(), x_last_ = State9::Zero();
  Matrix9 Phi_last_ = Matrix9::Identity();
  Vec3<Jet6> pj_, vj_, wj_;  ///< state with tangents over (v₀, ω₀) while !chained_
  std::vector<double> t_;
  std::vector<Eigen::Vector3d> p_;
  std::vector<Eigen::Matrix<double, 3, 9>> J_;
};

}  // namespace estimation
}  // namespace topspin
