/// @file The demo's closed loop for return planning (issue 21): every racket command is executed
/// on the simulator's TRUE ball at the hitting plane (racket law, optional execution noise on
/// the face angles and velocity) and the return flown with the world model over the real table;
/// the landing is scored against the target, its scatter against the planner's covariance.
#pragma once

#include <random>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "topspin/physics/model.h"
#include "topspin/physics/types.h"
#include "topspin/physics/racket.h"

namespace topspin {
namespace sim {

/// One command as the planner published it.
struct ReturnCommandRecord {
  double planned_at = 0.0;  ///< stamp of the prediction it was planned from [s]
  double hit_time = 0.0;    ///< planned contact time [s]
  bool feasible = false;
  rebound::RacketPose racket;
  Eigen::Vector2d target = Eigen::Vector2d::Zero();    ///< where it was asked to land [m]
  Eigen::Vector2d expected = Eigen::Vector2d::Zero();  ///< the planner's landing [m]
  Eigen::Matrix2d covariance = Eigen::Matrix2d::Zero();  ///< the planner's landing covariance [m^2]
  double plan_time = 0.0;   ///< [s]
};

struct ReturnScoreConfig {
  /// The command executed for a shot is the last one planned at least `lead` before the true
  /// contact (a robot needs that long to move the racket) [s].
  double lead = 0.05;
  double match_window = 0.05;  ///< |planned hit time - true hit time| at most this [s]
  double angle_sigma = 0.0;    ///< σ of the executed face angles [rad]
  double speed_sigma = 0.0;    ///< σ of the executed face velocity per axis [m/s]
  unsigned seed = 1;
};

struct ReturnScoreSummary {
  int shots = 0;           ///< shots that reached the hitting plane
  int commanded = 0;       ///< ... with a command planned in time
  int feasible = 0;        ///< ... a feasible one
  int landed = 0;          ///< executed returns that landed on the opponent's half
  std::vector<double> landing_errors;  ///< |landing - target| of the executed returns [m]
  double nees_mean = 0.0;  ///< mean (landing - expected)ᵀ P⁻¹ (...) [-] (0 when none)
  std::vector<double> plan_times;  ///< of every command received [s]
  /// The demo JSON's keys (null where not measured), as `"key": value` lines without braces.
  std::string jsonFields() const;
  std::string table() const;
};

class ReturnScorer {
 public:
  ReturnScorer(const physics::Model& world, const rebound::RacketParams& racket,
               const ReturnScoreConfig& config = {});
  void addCommand(const ReturnCommandRecord& c);
  /// A shot's true state at the hitting plane: executes the command for it (if any) and scores.
  void addTrueHit(const physics::BallState& hit);
  const ReturnScoreSummary& summary() const { return summary_; }
  /// Executes a racket command on `ball` over the real table: the landing (x, y) on the
  /// opponent's half, or false.
  bool execute(const physics::BallState& ball, rebound::RacketPose racket,
               Eigen::Vector2d* landing);

 private:
  physics::Model world_;
  rebound::RacketParams racket_;
  ReturnScoreConfig config_;
  std::mt19937 rng_;
  std::vector<ReturnCommandRecord> commands_;
  ReturnScoreSummary summary_;
  double nees_sum_ = 0.0;
  int nees_count_ = 0;
};

}  // namespace sim
}  // namespace topspin
