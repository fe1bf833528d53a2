/// @file Parameters of topspin/DemoScorer (config/demo_scorer.yaml).
/// The member initialisers are the defaults (the one place they live; the YAML documents
/// them and test_config_defaults checks they agree); declare() binds them into a ParamSet with
/// ranges and units.
#pragma once

#include <string>

#include "topspin/eval/prediction_score.h"
#include "topspin/ros/param_set.h"

namespace topspin {
namespace bridge {

/// topspin/DemoScorer (config/demo_scorer.yaml).
struct ScorerParams {
  /// The scoring: eval::ScoringConfig itself, read straight into (bounce_lead, hit_lead; the
  /// rest at the core's values), its defaults the core's.
  eval::ScoringConfig scoring;
  /// Longest wait after the simulator finished for the last shot's scored predictions (the
  /// summary is written as soon as a prediction past its last scored instant arrived) [s].
  double settle = 5.0;
  std::string summary_json = "";   ///< summary JSON path ("" = none)
  std::string summary_table = "";  ///< summary table path ("" = none)
};
void declare(ScorerParams* p, ParamSet* set);

}  // namespace bridge
}  // namespace topspin
