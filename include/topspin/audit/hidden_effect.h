/// @file Hidden-effect experiments: data simulated with one effect of the vocabulary on top of
/// the audit's experiment base model, for the tests and `topspin bench audit`.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "topspin/io/trajectory_csv.h"
#include "topspin/physics/model.h"
#include "topspin/sim/scene.h"

namespace topspin {
namespace audit {

/// The "current model" of the experiments: the `topspin` preset with constant drag and lift
/// factors equal to its mean C_D, C_M (so `spin_dependent_coefficients` is something the
/// current model lacks, and every other effect is a parameter differing from the model's).
physics::Model experimentBase();

/// Shots and measurement of the experiments: `shots` random shots (spin up to 500 rad/s, any
/// axis), 150 Hz camera, 2 mm noise.
struct ExperimentConfig {
  int shots = 24;
  std::uint64_t seed = 1;
  double noise_sigma = 0.002;  ///< [m]
  double rate_hz = 150.0;      ///< [Hz]
};

/// Flies the shots with `truth` (base plus the hidden effect) and returns what the cameras saw
/// (spin columns filled with the true initial spin).
std::vector<io::Trajectory> simulateExperiment(const physics::Model& truth,
                                               const ExperimentConfig& config);

}  // namespace audit
}  // namespace topspin
