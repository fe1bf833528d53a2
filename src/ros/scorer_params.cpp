#include "topspin/ros/scorer_params.h"

namespace topspin {
namespace bridge {

void declare(ScorerParams* p, ParamSet* s) {
  s->add("bounce_lead", &p->scoring.bounce_lead, 0.0, 5.0, "s");
  s->add("hit_lead", &p->scoring.hit_lead, 0.0, 5.0, "s");
  s->add("settle", &p->settle, 0.0, 60.0, "s");
  s->add("summary_json", &p->summary_json, {}, true);
  s->add("summary_table", &p->summary_table, {}, true);
}

}  // namespace bridge
}  // namespace topspin
