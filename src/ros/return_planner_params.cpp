#include "topspin/ros/return_planner_params.h"

namespace topspin {
namespace bridge {

void declare(ReturnPlannerParams* p, ParamSet* s) {
  planning::PlannerConfig& c = p->planner;
  planning::ReturnTarget& t = p->target;
  s->add("model", &p->model);
  s->add("setup", &p->setup);
  s->add("target_x", &t.landing.x(), 0.01, 1.37, "m");
  s->add("target_y", &t.landing.y(), -0.7625, 0.7625, "m");
  s->add("net_clearance", &t.net_clearance, 0.0, 2.0, "m");
  s->add("racket_law", &p->racket_law, {"friction", "speed_restitution", "linear", "constant"});
  s->add("restitution", &c.racket.restitution, 0.05, 1.2, "-");
  s->add("restitution_slope", &c.racket.restitution_slope, -1.0, 1.0, "s/m");
  s->add("friction", &c.racket.friction, 0.0, 3.0, "-");
  s->add("max_speed", &c.limits.max_speed, 0.1, 40.0, "m/s");
  s->add("max_tilt", &c.limits.max_tilt, 0.01, 1.5707963, "rad");
  s->add("racket_angle_sigma", &c.racket_angle_sigma, 0.0, 0.5, "rad");
  s->add("racket_speed_sigma", &c.racket_speed_sigma, 0.0, 5.0, "m/s");
  s->add("replan_period", &p->replan_period, 0.0, 10.0, "s");
}

std::string toPlanner(const ReturnPlannerParams& p, planning::PlannerConfig* c,
                      planning::ReturnTarget* t) {
  *c = p.planner;
  *t = p.target;
  if (!rebound::parseRacketLaw(p.racket_law, &c->racket.law))
    return "parameter ~racket_law: unknown law '" + p.racket_law + "'";
  const std::string bad = planning::validate(*c);
  return bad.empty() ? "" : "parameters: " + bad;
}

}  // namespace bridge
}  // namespace topspin
