/// @file Parameters of topspin/ReturnPlanner (config/return_planner.yaml), one table with ranges
/// and units (ParamSet), read straight into the core planner's configuration and target.
#pragma once

#include <string>

#include "topspin/planning/return_planner.h"
#include "topspin/ros/param_set.h"

namespace topspin {
namespace bridge {

/// The core's ReturnTarget with the nodelet's landing target x = 0.9 m (the core's 0.8 m is
/// what the planner's unit tests and `bench return` aim at, their figures in docs/results/).
inline planning::ReturnTarget returnTargetDefaults() {
  planning::ReturnTarget t;
  t.landing.x() = 0.9;
  return t;
}

struct ReturnPlannerParams {
  std::string model = "topspin";    ///< flight model of the return (preset or YAML)
  std::string setup = "ittf";       ///< the lab's table and net: ittf | no_net | YAML file
  std::string racket_law = "friction";  ///< friction|speed_restitution|linear|constant
  /// The planner: planning::PlannerConfig itself, read straight into (restitution,
  /// restitution_slope, friction of its racket; max_speed, max_tilt of its limits;
  /// racket_angle_sigma, racket_speed_sigma; the rest at the core's values), its defaults the
  /// core's; planner.racket.law from racket_law by toPlanner().
  planning::PlannerConfig planner;
  /// The target: planning::ReturnTarget itself (target_x, target_y: landing; net_clearance).
  /// Defaults the core's, but for the landing x: see returnTargetDefaults().
  planning::ReturnTarget target = returnTargetDefaults();
  double replan_period = 0.0;  ///< plan at most this often per flight (0: every prediction) [s]
};
void declare(ReturnPlannerParams* p, ParamSet* set);

/// The core configuration (p.planner with the law of racket_law) and target (p.target);
/// "" or a sentence naming the bad parameter.
std::string toPlanner(const ReturnPlannerParams& p, planning::PlannerConfig* config,
                      planning::ReturnTarget* target);

}  // namespace bridge
}  // namespace topspin
