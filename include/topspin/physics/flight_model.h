/// @file Flight (in-air) dynamics: gravity, drag, Magnus, spin-dependent coefficients, spin
/// decay, wind and buoyancy. Every term switchable; presets in model.h.
#pragma once

#include <cmath>
#include <string>

#include <Eigen/Core>

#include "topspin/physics/types.h"

namespace topspin {
namespace physics {

/// How drag and lift coefficients are given.
enum class AeroKind {
  /// Constant k_d [1/m] and k_m [-]: a = g - k_d |u| u + k_m ω × u  (000 eq 6).
  kConstant,
  /// Nakashima: C_D = a_D + b_D cos φ, C_M = a_M + b_M cos φ (002 eq 1-5), with
  /// k_d = ρ S C_D / 2m and k_m = ρ V C_M / m; optionally + c_DS S in C_D (see FlightParams).
  kSpinAxisDependent,
};

/// Parameters of the flight model. Units SI; u = v - wind is the air-relative velocity.
struct FlightParams {
  double gravity = 9.81;          ///< g [m/s^2], acts along -z
  bool drag = true;               ///< include the drag term
  bool magnus = true;             ///< include the Magnus (lift) term
  AeroKind aero = AeroKind::kConstant;
  double k_d = 0.1196;            ///< drag factor for kConstant [1/m] (000 eq 7)
  double k_m = 0.003;             ///< Magnus factor for kConstant [-]  (000 eq 8)
  double rho = 1.184;             ///< air density ρ [kg/m^3] (kSpinAxisDependent, buoyancy)
  double a_D = 0.505, b_D = 0.065;   ///< C_D = a_D + b_D cos φ (002 eq 3)
  double a_M = 0.094, b_M = -0.026;  ///< C_M = a_M + b_M cos φ (002 eq 3)
  /// Spin-dependent drag [-] (kSpinAxisDependent only): C_D = a_D + b_D cos φ + c_DS S with the
  /// spin parameter S = r |ω| / |u| [-] (r the ball radius [m]). 0 (the default) is 002 eq (3).
  double c_DS = 0.0;
  double spin_decay = 0.0;        ///< λ in dω/dt = -λ ω [1/s]
  Eigen::Vector3d wind = Eigen::Vector3d::Zero();  ///< air velocity in `table` [m/s]
  bool buoyancy = false;          ///< subtract ρ V g / m from gravity (000 eq 2)
  BallProperties ball;
};

/// Effective drag/lift factors at one instant.
struct AeroFactors {
  double k_d = 0.0;  ///< [1/m]
  double k_m = 0.0;  ///< [-]
};

/// cos φ of 002 eq (5): angle between the spin's (y',z') projection and the topspin axis y'.
/// Returns 1 (pure topspin convention) when the spin or horizontal velocity vanishes.
/// Sign: the paper's "topspin" axis is +y' (x' along the horizontal velocity). For a ball with
/// velocity +x, ω = +y gives ω × v along -z, i.e. the diving (topspin) ball, so cos φ = +1.
/// Inline: it sits in the integrator's inner loop.
inline double cosPhi(const Eigen::Vector3d& u, const Eigen::Vector3d& w) {
  // 002 eq (5): (u_x ω_y - u_y ω_x) / sqrt((u_x ω_y - u_y ω_x)^2 + (u_x^2 + u_y^2) ω_z^2)
  const double num = u.x() * w.y() - u.y() * w.x();
  const double den2 = num * num + (u.x() * u.x() + u.y() * u.y()) * w.z() * w.z();
  if (den2 <= 1e-24) return 1.0;
  return num / std::sqrt(den2);
}

/// Spin parameter S = r |ω| / |u| [-]; 0 when |u| vanishes.
inline double spinParameter(double radius, const Eigen::Vector3d& u, const Eigen::Vector3d& w) {
  const double speed = u.norm();
  return speed > 1e-12 ? radius * w.norm() / speed : 0.0;
}

/// Drag and lift factors for air-relative velocity u and spin w under params.
AeroFactors aeroFactors(const FlightParams& params, const Eigen::Vector3d& u,
                        const Eigen::Vector3d& w);

/// Acceleration of the ball [m/s^2] (000 eq 6 / 001 eq 4 / 002 eq 1).
Eigen::Vector3d acceleration(const FlightParams& params, const Eigen::Vector3d& v,
                             const Eigen::Vector3d& w);

/// Angular acceleration [rad/s^2] from spin decay.
Eigen::Vector3d spinRate(const FlightParams& params, const Eigen::Vector3d& w);

/// Validates parameters; returns an empty string when fine, else a sentence naming the field.
std::string validate(const FlightParams& params);

}  // namespace physics
}  // namespace topspin
