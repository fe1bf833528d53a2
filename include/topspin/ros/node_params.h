/// @file What every nodelet's parameters share: the `~model` and `~setup` loaders. Each
/// nodelet's own parameters are in its header (simulator_params.h, prediction_params.h,
/// rebound_params.h, scorer_params.h, return_planner_params.h, stereo_params.h,
/// spin_estimation_params.h, pan_tilt_tracker_params.h).
#pragma once

#include <string>

#include "topspin/physics/model.h"

namespace topspin {
namespace bridge {

/// Loads the `~model` parameter (preset name or YAML path) into *model; on failure returns
/// false with "parameter ~model: <reason>" in *error.
bool loadModelParam(const std::string& name_or_path, physics::Model* model, std::string* error);
/// As above, then puts the model on the `~setup` (preset name or YAML path, contracts.md section
/// 12); a bad setup returns false with "parameter ~setup: <file:line: field: reason>".
bool loadModelParam(const std::string& name_or_path, const std::string& setup,
                    physics::Model* model, std::string* error);

}  // namespace bridge
}  // namespace topspin
