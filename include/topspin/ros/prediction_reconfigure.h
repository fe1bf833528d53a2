/// @file dynamic_reconfigure of topspin/TrajectoryPrediction checked like its parameters
/// (issue 20 item 5): dynamic_reconfigure clamps to the .cfg range but lets NaN through (every
/// comparison with NaN is false), and `gate_chi2 nan` silently stopped every prediction.
#pragma once

#include <string>
#include <vector>

#include <topspin/PredictionConfig.h>

#include "topspin/ros/prediction_params.h"

namespace topspin {
namespace bridge {

/// Applies each value of *config to *params through the parameter table of declare()
/// (finite, in range, allowed strings). A refused value keeps the old parameter and is written
/// back into *config (so the server reports what is in use). Returns one line per refused
/// value ("parameter ~gate_chi2: must be in [1, 1000] -, got nan"), empty when all were taken.
std::vector<std::string> applyReconfigure(topspin::PredictionConfig* config,
                                          PredictionParams* params);

}  // namespace bridge
}  // namespace topspin
