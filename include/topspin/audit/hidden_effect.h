/// @file Hidden-effect experiments: data simulated with one effect of the vocabulary on top of
/// the audit's experiment base model, for the tests and `topspin bench audit`.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "topspin/audit/audit.h"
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

namespace topspin {
namespace audit {

/// A seeded random world the audit was not built for (issue 15): its own base rebound law
/// from the family, drag level, table height and spin range, and one hidden effect (or none),
/// flown by the simulator and measured at 150 Hz with 2 mm noise. The audit gets
/// experimentBase() as its current model, so every difference is something it must find or
/// absorb.
struct World {
  std::uint64_t seed = 0;
  /// "sliding_rolling" (ours, e random), "per_axis_restitution" (k_t 0.6-0.85, e 0.85-0.95),
  /// "linear_001" (001 eq 20: b_x 0.65-0.8, b_3 -(0.88-0.97), spin terms 001's),
  /// "speed_dependent_restitution" (ours with e(|v_z|) slope -0.06..-0.03 s/m).
  std::string law;
  double drag_scale = 1.0;      ///< the world's k_d / the base's, 0.9-1.1
  double table_dz = 0.0;        ///< the world's table surface height [m], ±0.03
  double spin_max = 0.0;        ///< shots' spin magnitude U[0, spin_max]: 0, 150, 300, 500
  bool spin_columns = false;    ///< measured spin written to the spin columns
  double spin_noise = 0.0;      ///< measured spin noise per axis [rad/s] (stated)
  std::string hidden;           ///< hidden effect ("" none)
  /// Its size (sim::applyEffect units; μ for friction). A table_offset has the sign of
  /// table_dz, so the two add up and never cancel.
  double hidden_size = 0.0;
  /// measured spin = spin_frame · true spin + noise (spin_measurement_frame; else identity).
  Eigen::Matrix3d spin_frame = Eigen::Matrix3d::Identity();
  physics::Model truth;         ///< base law, drag, table and hidden effect
  /// One line: law, drag, table, spin, columns, hidden effect and size.
  std::string describe() const;
};

/// What randomWorld may draw ("" or -1: at random).
struct WorldOptions {
  std::string law;     ///< force the base law
  std::string hidden;  ///< force the hidden effect ("none": no effect)
  double none_fraction = 0.1;  ///< chance of no hidden effect when it is drawn
  int spin_range = -1;         ///< index into {0, 150, 300, 500} rad/s
  int spin_columns = -1;       ///< 0 no, 1 yes
};

/// Hidden effects a world can draw: sim::effectNames() plus spin_measurement_frame. Spin
/// effects get a spin range of 300 or 500 rad/s; magnus and spin_measurement_frame get spin
/// columns (without them a k_m scale and the spin magnitude are one factor); friction and
/// speed-slope effects only on the friction law (the others have neither).
const std::vector<std::string>& worldEffects();

/// Draws a world from `seed` (same seed, same world).
World randomWorld(std::uint64_t seed, const WorldOptions& options = {});

/// Flies `shots` shots (speed 4-14 m/s, spin up to world.spin_max, any axis) in the world
/// (shots and noise seeded from world.seed).
std::vector<io::Trajectory> simulateWorld(const World& world, int shots);

/// Findings the audit may make on the world's data with no hidden effect: the base-level
/// ones (rebound_law, drag, table_offset, and restitution_speed_dependence in a
/// speed-dependent world).
bool isBaseFinding(const World& world, const std::string& effect);

/// The name the audit gives the world's hidden effect: its first finding that is not a
/// base-level one (isBaseFinding); when there is none, a base-level hidden effect (drag,
/// table_offset) if it was found, else "none". Right when it equals the hidden effect
/// ("none" for a world without one).
std::string firstNamed(const World& world, const std::vector<Finding>& findings);

}  // namespace audit
}  // namespace topspin
