/// @file Ball-racket rebound: the table's rebound laws applied in the moving, tilted racket
/// frame, and their fit to measured racket bounces.
///
/// 000 notes that its bounce model "is also applicable for collision between the ball and the
/// racket" with other coefficients; 002 names the racket's velocity and orientation at the
/// predicted hitting point as the robot's next subtask. A racket is a plane through its centre
/// with a unit face normal n and a velocity v_r (translation only: a racket's rotation during
/// the 1-2 ms of contact moves its face by well under a millimetre). In the racket frame
/// (origin moving with v_r, +z along n) the ball's relative velocity u = v - v_r arrives with
/// u_z < 0 and its contact point is at -r ẑ, exactly as on the table (rebound_law.h), so every
/// law here is a table law evaluated on (u, ω) and mapped back.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

#include "topspin/physics/rebound_law.h"

namespace topspin {
namespace rebound {

enum class RacketLaw {
  /// 000's friction model (eq 22-28) with racket coefficients: restitution e and Coulomb
  /// friction μ, sliding or rolling at separation (thin shell, the table's kSlidingRolling).
  kFriction,
  /// The friction model with a restitution falling linearly with the normal impact speed:
  /// e(|u_z|) = e + slope (|u_z| - speed_ref) (measured racket restitution does this).
  kSpeedRestitution,
  /// 001 eq (20), linear in (u, ω), made isotropic about the normal (a racket has no preferred
  /// tangential axis): b1 = (a_vv, a_vw), b2 = (a_vv, -a_vw), b3 = a_n, b4 = (-a_wv, a_ww),
  /// b5 = (a_wv, a_ww), b6 = a_wn.
  kLinear,
  /// Baseline: constant per-axis coefficients without velocity-spin coupling,
  /// u_t' = c_t u_t, u_z' = -c_n u_z, ω' = c_w ω.
  kConstant,
};

const char* toString(RacketLaw law);
/// Parses "friction", "speed_restitution", "linear", "constant"; false if unknown.
bool parseRacketLaw(const std::string& s, RacketLaw* law);
/// Every law, in the order above.
std::vector<RacketLaw> racketLaws();

/// Parameters of every racket law (only those of `law` are used).
struct RacketParams {
  RacketLaw law = RacketLaw::kFriction;
  double radius = 0.020;          ///< ball radius r [m]
  // kFriction, kSpeedRestitution
  double restitution = 0.85;      ///< e at speed_ref [-]
  double restitution_slope = 0.0; ///< de/d|u_z| (kSpeedRestitution only) [s/m]
  double speed_ref = 6.0;         ///< normal speed at which e = restitution [m/s]
  double friction = 0.3;          ///< μ [-]
  // kLinear (001 eq 20, isotropic)
  double a_vv = 0.6, a_vw = 0.008, a_n = -0.85, a_wv = 30.0, a_ww = 0.4, a_wn = 1.0;
  // kConstant
  double c_t = 0.6, c_n = 0.85, c_w = 0.4;
};

/// The racket at the instant of contact (table frame).
struct RacketPose {
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();      ///< unit face normal n (toward the ball)
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();     ///< face velocity v_r [m/s]
};

/// Number of free parameters of `law` and their names, in the order of params/setParams.
std::vector<std::string> parameterNames(RacketLaw law);
/// The free parameters of params.law as a vector (order of parameterNames).
std::vector<double> params(const RacketParams& p);
/// Writes the free parameters back (throws std::invalid_argument on a size mismatch).
void setParams(const std::vector<double>& values, RacketParams* p);
/// "" when fine, else a sentence naming the bad field.
std::string validate(const RacketParams& p);

/// The law in the racket frame: (u, ω) with u_z < 0 -> emergent (u', ω').
ReboundResult applyRacketLaw(const RacketParams& p, const Eigen::Vector3d& u_in,
                             const Eigen::Vector3d& w_in);

/// Rotation R from the table frame into a racket frame whose +z is `normal` (R n = ẑ).
Eigen::Matrix3d racketFrame(const Eigen::Vector3d& normal);

/// The ball leaving the racket: v_in, w_in in the table frame [m/s, rad/s] -> emergent v, w in
/// the table frame. Throws std::invalid_argument when the normal is not a finite non-zero
/// vector or the ball does not approach the face (u·n >= 0).
ReboundResult racketRebound(const RacketParams& p, const Eigen::Vector3d& v_in,
                            const Eigen::Vector3d& w_in, const RacketPose& racket);

/// The racket as executed with an error: the face normal tilted by `about_t1` then `about_t2`
/// [rad] about its tangents t1 = ẑ × n / |ẑ × n| (ŷ × n for a horizontal face) and t2 = n × t1,
/// and the face velocity offset by `dv` in the table frame [m/s]. The one execution-error
/// model: the return planner's landing covariance differentiates it, the demo's scorer draws
/// it (σ per angle, σ per velocity axis).
RacketPose perturbRacket(const RacketPose& racket, double about_t1, double about_t2,
                         const Eigen::Vector3d& dv);

/// One measured racket bounce in the racket frame (racket at rest, normal +z).
struct RacketBounce {
  Eigen::Vector3d v_in, w_in, v_out, w_out;  ///< [m/s], [rad/s]
};

/// Reads a racket-bounce CSV with the columns spin_before_{x,y,z}, spin_after_{x,y,z},
/// v_in_{x,y,z}, v_out_{x,y,z} (others ignored; `#` comments). Throws std::runtime_error
/// naming the file and line for a missing column, a non-numeric or non-finite field, or a
/// ball that does not approach the face (v_in_z >= 0).
std::vector<RacketBounce> readRacketBounces(const std::string& path);

/// Errors of a law over a set of bounces.
struct RacketScore {
  double velocity_rms = 0.0;  ///< RMS of |v_out predicted - measured| [m/s]
  double spin_rms = 0.0;      ///< RMS of |ω_out predicted - measured| [rad/s]
  size_t bounces = 0;
};
RacketScore scoreRacket(const RacketParams& p, const std::vector<RacketBounce>& data);

/// Fit of one law's free parameters to measured bounces (Ceres, robust least squares on the
/// outgoing velocity with σ_v and the outgoing spin with σ_v / r, i.e. the contact point's
/// velocity weighted like the centre's).
struct RacketFit {
  RacketParams params;
  RacketScore train;
  double cost = 0.0;  ///< final ½ Σ r² [-]
  bool converged = false;
};
RacketFit fitRacketLaw(RacketLaw law, const std::vector<RacketBounce>& train,
                       double velocity_sigma = 0.1);

}  // namespace rebound
}  // namespace topspin
