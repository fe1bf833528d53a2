/// @file Return planning: the racket normal and velocity that send the ball to a target on the
/// opponent's half, through the racket rebound law (physics/racket.h) and the flight model.
///
/// 002 names this as the subtask after prediction: "the racket motion means the velocity and
/// orientation at the predicted position and at the time of arrival", chosen "to make the ball
/// hit by the racket arrive to desired points in the opponent's court using the aerodynamics
/// model and rebound model of the racket".
///
/// Unknowns (5): the face normal n by yaw α and pitch β about the nominal normal, and the face
/// velocity v_r in the face frame (normal speed s_n, tangential s_1, s_2). Residuals (6): the
/// landing point's error (2), the height at which the return crosses the net plane against a
/// chosen crossing height (1: it fixes the arc, fast and flat or slow and high), and either the
/// outgoing spin against a requested spin (3) or, without one, the tangential face speed
/// (a weak preference for a push along the normal). Without a spin request the minimum of
/// that cost is the root of the square sub-problem in (α, β, s_n) with s_1 = s_2 = 0 (landing
/// and crossing, 3 equations, cost 0), solved directly; with one, the full 5-unknown
/// least-squares problem is solved from that root. Both by Levenberg-Marquardt with Broyden's
/// rank-1 Jacobian updates (one flight per iteration; the forward-difference Jacobian through
/// the racket law and the RK4 flight only at the start and after a failed step) from one start
/// per candidate crossing height; among the feasible solutions the one with the smallest
/// landing spread under the ball's own uncertainty (J Σ Jᵀ) wins.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

#include "topspin/physics/model.h"
#include "topspin/physics/propagator.h"
#include "topspin/physics/types.h"
#include "topspin/physics/racket.h"

namespace topspin {
namespace planning {

/// Where the return should go (table frame).
struct ReturnTarget {
  Eigen::Vector2d landing{0.8, 0.0};  ///< (x, y) of the bounce on the opponent's half [m]
  double net_clearance = 0.05;        ///< at least this far above the net top at x = 0 [m]
  bool has_spin = false;              ///< also ask for the outgoing spin below
  Eigen::Vector3d spin = Eigen::Vector3d::Zero();  ///< outgoing spin [rad/s]
  double spin_sigma = 20.0;           ///< how closely the spin is asked for [rad/s]
};

/// What the racket (the robot arm) can do.
struct RacketLimits {
  double max_speed = 10.0;  ///< |v_r| [m/s]
  double max_tilt = 1.2;    ///< angle between n and nominal_normal [rad]
  Eigen::Vector3d nominal_normal = Eigen::Vector3d::UnitX();  ///< face toward the opponent
};

struct PlannerConfig {
  rebound::RacketParams racket;
  RacketLimits limits;
  /// Candidate heights of the return above the net top where it crosses x = 0 [m]; each is
  /// one start, the feasible one with the smallest landing spread wins.
  std::vector<double> crossing_heights = {0.12, 0.35};
  /// Solver budget per candidate: the first candidate may take 3 x max_iterations Broyden
  /// steps (one flight each), the others, once one is feasible, max_iterations.
  int max_iterations = 25;
  double landing_tolerance = 1e-3;  ///< accepted landing miss of the solved plan [m]
  double dt = 0.02;                 ///< RK4 step of the return's flight [s]
  /// Weight of the tangential face speed without a spin request [1/(m/s)] (in units of the
  /// landing residual's 1 cm).
  double tangential_weight = 0.05;
  /// σ of the racket's execution error (rebound::perturbRacket): each of the two face tilts
  /// [rad] and each table-frame axis of the face velocity [m/s] (0: exact); adds their effect
  /// to the landing covariance.
  double racket_angle_sigma = 0.0;
  double racket_speed_sigma = 0.0;
};

/// "" when fine, else a sentence naming the bad field.
std::string validate(const PlannerConfig& config);
/// "" when fine, else a sentence naming the bad field (target off the opponent's half, ...).
std::string validate(const ReturnTarget& target, const physics::TableGeometry& table);

struct ReturnPlan {
  bool feasible = false;
  std::string reason;                 ///< why not, when infeasible
  physics::BallState incoming;        ///< the ball at contact (the plan's input)
  rebound::RacketPose racket;         ///< face normal and velocity at contact
  Eigen::Vector3d racket_position = Eigen::Vector3d::Zero();  ///< contact point on the face [m]
  physics::BallState outgoing;        ///< the ball leaving the racket
  Eigen::Vector2d landing = Eigen::Vector2d::Zero();  ///< expected bounce (x, y) [m]
  double landing_time = 0.0;          ///< [s]
  Eigen::Matrix2d landing_covariance = Eigen::Matrix2d::Zero();  ///< [m^2]
  double net_height_above_top = 0.0;  ///< return's height above the net top at x = 0 [m]
  int candidates = 0, feasible_candidates = 0;
  int flights = 0;  ///< return flights the plan cost (its work: ~7 us each)
};

/// The landing of a given return (no solving): what the racket command will do.
struct ReturnFlight {
  bool lands = false;                 ///< reached the surface plane going down
  Eigen::Vector2d landing = Eigen::Vector2d::Zero();
  double landing_time = 0.0;
  bool crosses_net_plane = false;
  double net_plane_height = 0.0;      ///< ball centre height above the surface at x = 0 [m]
  physics::BallState outgoing;
};

class ReturnPlanner {
 public:
  /// Throws std::invalid_argument when validate(config) fails.
  ReturnPlanner(const physics::Model& model, const PlannerConfig& config = {});
  const PlannerConfig& config() const { return config_; }

  /// Plans the return of `ball` (the predicted state at contact, table frame) with its 9x9
  /// covariance over (p, v, ω). Never throws for a bad ball: infeasible with the reason.
  ReturnPlan plan(const physics::BallState& ball, const Eigen::Matrix<double, 9, 9>& covariance,
                  const ReturnTarget& target) const;

  /// Flies the return of `ball` off `racket` over an unbounded surface plane without a net
  /// (the landing and the net-plane height as smooth functions of the command).
  ReturnFlight flyReturn(const physics::BallState& ball, const rebound::RacketPose& racket) const;

  /// Face normal from the yaw α and pitch β about the nominal normal.
  Eigen::Vector3d normalFromAngles(double yaw, double pitch) const;

 private:
  physics::Model model_;       ///< the real table, for the checks
  physics::Model open_model_;  ///< the same flight over an unbounded plane, no net
  physics::Propagator real_;   ///< flights over model_
  physics::Propagator open_;   ///< flights over open_model_
  PlannerConfig config_;
  Eigen::Matrix3d nominal_frame_;  ///< columns: nominal normal, its two tangents
};

}  // namespace planning
}  // namespace topspin
