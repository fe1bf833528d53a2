/// @file Ball-table rebound models: what leaves the table given what arrives.
///
/// All models act at the contact instant on the centre velocity v and spin ω in the
/// `table` frame (z up). The contact point's velocity is v_b = v + ω × (-r ẑ)
/// = (v_x - r ω_y, v_y + r ω_x, v_z), as in 000 eq (18)-(19).
#pragma once

#include <string>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace topspin {
namespace rebound {

enum class ReboundKind {
  /// Chen 2010 friction model, sliding (eq 22-23) and rolling (eq 26-27) branches, switch eq 25/28.
  kChenFriction,
  /// Sliding/rolling rigid-shell model with restitution e and Coulomb friction μ, general
  /// moment of inertia; equals kChenFriction for a thin shell (I = 2/3 m r^2).
  kSlidingRolling,
  /// Zhang 2014 linear least-squares model, 001 eq (20) with b1..b6.
  kZhangLinear,
  /// Chen 2010's linear "LWR" baseline, 000 eq (36)-(37), applied to the centre velocity; spin
  /// is left unchanged (the baseline has no spin).
  kChenLinear,
};

/// Parameters of every rebound model (only those of `kind` are used).
struct ReboundParams {
  ReboundKind kind = ReboundKind::kSlidingRolling;
  double radius = 0.020;  ///< r [m]
  // kChenFriction / kSlidingRolling
  double restitution = 0.93;       ///< k_v (000 eq 13) or e [-]
  double restitution_slope = 0.0;  ///< e(|v_z|) = e + slope * (|v_z| - 3 m/s) [s/m]
  double friction = 0.25;          ///< μ [-]
  double inertia_factor = 2.0 / 3.0;  ///< I / (m r^2) (kSlidingRolling only) [-]
  // kZhangLinear: 001 eq (20)
  Eigen::Vector2d b1{0.75, 0.0015}, b2{0.75, 0.0015};
  double b3 = -0.97;
  Eigen::Vector2d b4{-26.0, 0.53}, b5{25.0, 0.6};
  double b6 = 0.9;
  // kChenLinear: 000 eq (36)-(37)
  double kx = 0.648819, cx = 0.010491, ky = 0.643550, cy = 0.024064, kz = -0.707392,
         cz = 0.468110;
};

/// Emergent velocity and spin.
struct ReboundResult {
  Eigen::Vector3d v = Eigen::Vector3d::Zero();
  Eigen::Vector3d w = Eigen::Vector3d::Zero();
  bool rolling = false;  ///< the rolling branch (contact point ends at rest) was taken
};

/// Applies the model to the incident velocity v_in [m/s] and spin w_in [rad/s] (v_in.z < 0).
ReboundResult applyRebound(const ReboundParams& params, const Eigen::Vector3d& v_in,
                           const Eigen::Vector3d& w_in);

/// Contact point velocity v_b (000 eq 18-19).
Eigen::Vector3d contactVelocity(const Eigen::Vector3d& v, const Eigen::Vector3d& w, double r);

/// The sliding-ratio of 000 eq (25): μ (1 + k_v) |v_iz| / |v_b,xy| (inf when v_b,xy = 0).
double slidingRatio(const ReboundParams& params, const Eigen::Vector3d& v_in,
                    const Eigen::Vector3d& w_in);

/// "" when fine, else a sentence naming the bad field.
std::string validate(const ReboundParams& params);

const char* toString(ReboundKind kind);
/// Parses "chen_friction", "sliding_rolling", "zhang_linear", "chen_linear"; false if unknown.
bool parseReboundKind(const std::string& s, ReboundKind* kind);

}  // namespace rebound
}  // namespace topspin
