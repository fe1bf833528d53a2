/// @file Parameters of topspin/ReboundModel (config/rebound.yaml).
/// The member initialisers are the defaults (the one place they live; the YAML documents
/// them and test_config_defaults checks they agree); declare() binds them into a ParamSet with
/// ranges and units.
#pragma once

#include <string>

#include "topspin/estimation/bounce_detector.h"
#include "topspin/estimation/rebound_learner.h"
#include "topspin/ros/param_set.h"

namespace topspin {
namespace bridge {

/// topspin/ReboundModel (config/rebound.yaml).
struct ReboundNodeParams {
  std::string model = "topspin";  ///< flight model (for the contact) and rebound prior
  std::string setup = "ittf";     ///< the lab's table and net: ittf | no_net | YAML file
  std::string rebound_kind = "sliding_rolling";  ///< sliding_rolling|chen_friction|zhang_linear|chen_linear
  /// The learner (min_samples, max_samples, fit_spin_rows, prior_weight; the rest at the core's
  /// defaults) and the bounce detector (max_contact_height, settle_states, max_gap): the core's
  /// configurations themselves, their defaults the core's.
  rebound::LearnerConfig learner;
  rebound::BounceDetectorConfig detector;
};
void declare(ReboundNodeParams* p, ParamSet* set);

}  // namespace bridge
}  // namespace topspin
