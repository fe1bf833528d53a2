/// @file Parameters of topspin/BallSimulator (config/simulator.yaml).
/// The member initialisers are the defaults (the one place they live; the YAML documents
/// them and test_config_defaults checks they agree); declare() binds them into a ParamSet with
/// ranges and units.
#pragma once

#include <string>

#include "topspin/ros/param_set.h"
#include "topspin/sim/return_score.h"
#include "topspin/sim/scene.h"

namespace topspin {
namespace bridge {

/// The core's ShotConfig with the values the live simulator runs differently: endless shots
/// (0), launch speeds 4-9 m/s, spins up to 300 rad/s and no serves, the rallies of the demo
/// and its rostests. The core's (20 shots, 3-15 m/s, 600 rad/s, a quarter serves) are what
/// `simulate`, the benches and the offline scorers draw (their figures in docs/results/).
inline sim::ShotConfig simulatorShotDefaults() {
  sim::ShotConfig c;
  c.shots = 0;
  c.speed_min = 4.0;
  c.speed_max = 9.0;
  c.spin_max = 300.0;
  c.serve_fraction = 0.0;
  return c;
}

/// topspin/BallSimulator (config/simulator.yaml).
struct SimulatorParams {
  std::string model = "topspin";  ///< world model: preset name or YAML file
  std::string setup = "ittf";     ///< the lab's table and net: ittf | no_net | YAML file
  std::string frame = "table";    ///< frame of the published observations
  int seed = 1;                   ///< random seed of the shots and the returns [-]
  /// The shots and their measurement: sim::ShotConfig and sim::MeasurementConfig themselves,
  /// read straight into (shots, speed_min/max, spin_min/max, spin_axes, serve_fraction; rate_hz,
  /// noise_sigma, drop_prob, outlier_prob, outlier_sigma, tail_s; the rest at the core's
  /// values). Defaults the core's measurement, and for the shots see simulatorShotDefaults().
  sim::ShotConfig shots = simulatorShotDefaults();
  sim::MeasurementConfig measurement;
  double gap_s = 0.4;             ///< pause between shots [s]
  double start_delay = 1.0;       ///< wait before the first shot [s]
  /// Fly nothing until a message on sim/start (std_msgs/Empty) instead of after start_delay
  /// (tests start the shots once every subscriber they need is connected).
  bool wait_for_start = false;
  bool publish_spin = false;      ///< also publish the true spin on `spin` (METHOD_GIVEN)
  std::string cameras_file = "";  ///< config/cameras.yaml: static camera frames for tf2
  /// Image mode: render the stereo pair of each frame (sim::SceneRenderer) and publish
  /// Image + CameraInfo per position camera instead of the observation; the simulator then
  /// drives /clock (run with /use_sim_time) and advances it frame by frame.
  bool render_images = false;
  /// Also simulate the two pan-tilt heads (joint states, commands, tf, long-lens views when
  /// the ball is in view; the heads from the shared pantilt/ namespace, config/pan_tilt_heads.yaml).
  bool render_pantilt = false;
  /// Return planning (topspin/ReturnPlanner, sim::ReturnExecutor): sim::ReturnExecutionConfig
  /// itself (return_lead, return_angle_sigma, return_speed_sigma: the command executed on the
  /// true ball at the hitting plane is the last one planned at least lead before the contact,
  /// with that execution noise), its defaults the core's; its seed from `seed`.
  sim::ReturnExecutionConfig returns;
};
void declare(SimulatorParams* p, ParamSet* set);
/// The shot and return configurations with their seeds from p.seed.
void simulatorConfigs(const SimulatorParams& p, sim::ShotConfig* shots,
                      sim::ReturnExecutionConfig* returns);

}  // namespace bridge
}  // namespace topspin
