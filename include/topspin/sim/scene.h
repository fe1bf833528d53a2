/// @file The simulated scene: shots from the opponent's side toward the robot, flown with a
/// model, measured at a camera rate with noise, drops, outliers and timestamp jitter.
#pragma once

#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "topspin/io/trajectory_csv.h"
#include "topspin/physics/propagator.h"

namespace topspin {
namespace sim {

/// Random shots (serves and rally balls) toward the robot's half.
struct ShotConfig {
  int shots = 20;
  std::uint64_t seed = 1;
  double speed_min = 3.0, speed_max = 15.0;  ///< launch speed [m/s]
  double spin_min = 0.0, spin_max = 600.0;   ///< spin magnitude [rad/s]
  /// "any" (uniform axis), "topback" (axis ±y: topspin/backspin), "none".
  std::string spin_axes = "any";
  double serve_fraction = 0.25;  ///< share of serves (bounce on the opponent's half first)
  int max_tries = 5000;          ///< rejection-sampling budget per shot
};

/// The camera system's measurement of the flight.
struct MeasurementConfig {
  double rate_hz = 150.0;       ///< camera rate [Hz]
  double noise_sigma = 0.002;   ///< Gaussian position noise per axis [m]
  double drop_prob = 0.0;       ///< probability a frame is lost
  double outlier_prob = 0.0;    ///< probability a frame is a gross outlier
  double outlier_sigma = 0.15;  ///< outlier displacement per axis [m]
  double jitter_sigma = 0.0;    ///< timestamp jitter [s]
  double tail_s = 0.05;         ///< keep measuring this long after the hitting plane [s]
};

/// What really happened in one shot.
struct ShotTruth {
  std::string id;
  physics::BallState initial;
  physics::FlightResult flight;  ///< events: bounces, hit plane (x = -1.37 by default)
  bool has_bounce = false, has_hit = false;
  physics::Event bounce;  ///< first bounce on the robot's half
  physics::Event hit;     ///< hitting-plane crossing
};

struct SimulatedShot {
  ShotTruth truth;
  io::Trajectory measured;
};

/// Draws `config.shots` valid shots (clearing the net, bouncing on the robot's half, reaching
/// the hitting plane) flown by `model`; throws std::runtime_error when the budget is spent.
std::vector<physics::BallState> generateShots(const ShotConfig& config,
                                              const physics::Model& model);

/// Flies one shot and records its truth (hitting plane x = `hit_x`).
ShotTruth flyShot(const std::string& id, const physics::BallState& initial,
                  const physics::Model& model, double hit_x = -1.37);

/// Measures a flown shot. Deterministic in `rng`.
io::Trajectory measure(const ShotTruth& truth, const physics::Model& model,
                       const MeasurementConfig& config, std::mt19937_64& rng);

/// generateShots + flyShot + measure for every shot (ids "shot-000", ...).
std::vector<SimulatedShot> simulate(const ShotConfig& shots, const MeasurementConfig& meas,
                                    const physics::Model& model);

/// Ground-truth CSV: one row per shot with initial state, spin, first bounce and hit events.
std::string truthCsv(const std::vector<ShotTruth>& truths);

/// Validation of the configurations ("" when fine).
std::string validate(const ShotConfig& c);
std::string validate(const MeasurementConfig& c);

}  // namespace sim
}  // namespace topspin
