#include "topspin/ros/rebound_params.h"

namespace topspin {
namespace bridge {

void declare(ReboundNodeParams* p, ParamSet* s) {
  s->add("model", &p->model);
  s->add("setup", &p->setup);
  s->add("rebound_kind", &p->rebound_kind,
         {"sliding_rolling", "chen_friction", "zhang_linear", "chen_linear"});
  s->add("min_samples", &p->learner.min_samples, 1, 100000);
  s->add("max_samples", &p->learner.max_samples, 1, 100000);
  s->add("fit_spin_rows", &p->learner.fit_spin_rows);
  s->add("prior_weight", &p->learner.prior_weight, 0.0, 1000.0, "-");
  s->add("max_contact_height", &p->detector.max_contact_height, 0.001, 0.999, "m");
  s->add("settle_states", &p->detector.settle_states, 1, 1000);
  s->add("max_gap", &p->detector.max_gap, 0.001, 9.99, "s");
}

}  // namespace bridge
}  // namespace topspin
