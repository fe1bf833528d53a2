/// @file The demo's closed loop for return planning (issue 21). The simulator executes each
/// shot's racket command on its TRUE ball at the hitting plane (ReturnExecutor: the racket law,
/// optional execution noise on the face angles and velocity, the return flown with the world
/// model over the real table) and reports the landing; the scorer (ReturnScorer) scores that
/// landing against the command's target and its scatter against the planner's covariance.
#pragma once

#include <cstdint>
#include <map>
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

struct ReturnExecutionConfig {
  /// The command executed for a shot is the last one planned at least `lead` before the true
  /// contact (a robot needs that long to move the racket) [s].
  double lead = 0.05;
  double match_window = 0.05;  ///< |planned hit time - true hit time| at most this [s]
  double angle_sigma = 0.0;    ///< σ of the executed face angles [rad] (rebound::perturbRacket)
  double speed_sigma = 0.0;    ///< σ of the executed face velocity per axis [m/s]
  std::uint64_t seed = 1;
};

/// "" when fine, else a sentence naming the bad field.
std::string validate(const ReturnExecutionConfig& config);

/// What the simulator did with one shot at its hitting plane.
struct ReturnExecution {
  double hit_time = 0.0;      ///< true contact time [s]
  bool commanded = false;     ///< a command planned in time (lead, match window) was there
  double command_stamp = 0.0; ///< its planned_at (the key of the command) [s]
  bool feasible = false;      ///< ... and it was feasible (only then executed)
  bool landed = false;        ///< the executed return's first event: a bounce on the far half
  Eigen::Vector2d landing = Eigen::Vector2d::Zero();  ///< that bounce (x, y) [m]
};

/// The simulator's racket: keeps the commands it receives and executes one per shot.
class ReturnExecutor {
 public:
  /// Throws std::invalid_argument when validate(config) or rebound::validate(racket) fails.
  ReturnExecutor(const physics::Model& world, const rebound::RacketParams& racket,
                 const ReturnExecutionConfig& config = {});
  void addCommand(const ReturnCommandRecord& c);
  /// A shot's true state at the hitting plane: picks its command (the last planned at least
  /// `lead` before hit.t, planned for a contact within `match_window` of it) and executes it.
  ReturnExecution executeAtHit(const physics::BallState& hit);
  /// Executes a racket command on `ball` over the real table (execution noise drawn when
  /// configured): the landing (x, y) on the opponent's half, or false.
  bool execute(const physics::BallState& ball, rebound::RacketPose racket,
               Eigen::Vector2d* landing);

 private:
  physics::Model world_;
  rebound::RacketParams racket_;
  ReturnExecutionConfig config_;
  std::mt19937_64 rng_;
  std::vector<ReturnCommandRecord> commands_;
};

struct ReturnScoreSummary {
  int shots = 0;           ///< shots that reached the hitting plane (executions reported)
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

/// Scores the simulator's executions against the commands the planner published.
class ReturnScorer {
 public:
  void addCommand(const ReturnCommandRecord& c);
  /// One shot as the simulator executed it; its command (by command_stamp) must have been
  /// added for the landing to be scored (false when it was not: counted, not scored).
  bool addExecution(const ReturnExecution& e);
  const ReturnScoreSummary& summary() const { return summary_; }

 private:
  std::map<std::int64_t, ReturnCommandRecord> commands_;  ///< by planned_at [us]
  ReturnScoreSummary summary_;
  double nees_sum_ = 0.0;
  int nees_count_ = 0;
};

}  // namespace sim
}  // namespace topspin
