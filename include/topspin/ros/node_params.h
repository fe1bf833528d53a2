/// @file The parameters of each nodelet: one struct whose member initialisers are the defaults
/// (the one place they live; config/*.yaml documents them and a test checks they agree) and one
/// declare() that binds them into a ParamSet with ranges and units.
#pragma once

#include <string>

#include "topspin/estimation/bounce_detector.h"
#include "topspin/estimation/rebound_learner.h"
#include "topspin/physics/model.h"
#include "topspin/physics/setup.h"
#include "topspin/ros/param_set.h"

namespace topspin {
namespace bridge {

/// topspin/BallSimulator (config/simulator.yaml).
struct SimulatorParams {
  std::string model = "topspin";  ///< world model: preset name or YAML file
  std::string setup = "ittf";     ///< the lab's table and net: ittf | no_net | YAML file
  std::string frame = "table";    ///< frame of the published observations
  int shots = 0;                  ///< shots to fly, 0 = forever [-]
  int seed = 1;                   ///< random seed [-]
  double speed_min = 4.0;         ///< launch speed range [m/s]
  double speed_max = 9.0;
  double spin_min = 0.0;          ///< spin magnitude range [rad/s]
  double spin_max = 300.0;
  std::string spin_axes = "any";  ///< any | topback | none
  double serve_fraction = 0.0;    ///< share of serves [-]
  double rate_hz = 150.0;         ///< camera rate [Hz]
  double noise_sigma = 0.002;     ///< position noise per axis [m]
  double drop_prob = 0.0;         ///< probability a frame is lost [-]
  double outlier_prob = 0.0;      ///< probability of a gross outlier [-]
  double outlier_sigma = 0.15;    ///< outlier displacement per axis [m]
  double tail_s = 0.05;           ///< keep observing after the hitting plane [s]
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
  /// Return planning (topspin/ReturnPlanner, sim::ReturnExecutor): the racket command executed
  /// on the true ball at the hitting plane is the last one planned at least this long before
  /// the contact [s]; execution noise on the face angles [rad] and velocity [m/s] (0: exact).
  double return_lead = 0.05;
  double return_angle_sigma = 0.0;
  double return_speed_sigma = 0.0;
};
void declare(SimulatorParams* p, ParamSet* set);

/// topspin/TrajectoryPrediction (config/prediction.yaml).
struct PredictionParams {
  std::string model = "topspin";  ///< flight/rebound model: preset name or YAML file
  std::string setup = "ittf";     ///< the lab's table and net: ittf | no_net | YAML file
  double net_sigma_floor = 0.005; ///< measurement σ floor at the net plane [m]
  std::string frame = "table";    ///< frame the filter runs in; observations must be in it
  double accel_noise = 0.5;       ///< EKF acceleration noise density [m/s^2/sqrt(Hz)]
  double spin_noise = 5.0;        ///< EKF spin random walk [rad/s/sqrt(s)]
  double gate_chi2 = 16.27;       ///< innovation gate (chi-square, 3 dof) [-]
  bool spin_as_state = true;      ///< estimate spin from the trajectory in the state
  /// spin_as_state false: the `spin` input is the prior of ω in the state (estimation::EkfConfig)
  bool spin_input_prior = true;
  double init_velocity_sigma = 5.0;  ///< prior σ of v at initialisation [m/s]
  double init_spin_sigma = 300.0;    ///< prior σ of ω at initialisation [rad/s]
  double max_gap = 0.1;           ///< restart the track after this long without data [s]
  int max_consecutive_rejections = 5;  ///< restart after this many gated observations [-]
  std::string hit_plane_axis = "x";    ///< x | z
  double hit_plane_value = -1.37;      ///< hitting plane coordinate [m]
  double horizon = 1.5;           ///< longest prediction [s]
  double arc_dt = 0.01;           ///< arc sample spacing [s]
  double integration_dt = 0.005;  ///< RK4 step of the prediction [s]
  int min_track_length = 5;       ///< observations in a flight before predicting [-]
  double spin_timeout = 0.3;      ///< a spin older than this is not used [s]
  double silent_timeout = 1.0;    ///< warn when no observation arrives for this long [s]
  bool use_rebound_parameters = true;  ///< apply /topspin/rebound/parameters to the model
  bool bounce_hypotheses = true;  ///< test bounce hypotheses on gated observations near a bounce
  double hypothesis_velocity_sigma = 1.0;  ///< rebound-model error under a hypothesis [m/s]
  io::StampGateConfig stamps;     ///< stamp gate of observation and spin (io::StampGate)
};
void declare(PredictionParams* p, ParamSet* set);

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

/// topspin/DemoScorer (config/demo_scorer.yaml).
struct ScorerParams {
  double bounce_lead = 0.1;        ///< bounce error of the last prediction this long before it [s]
  double hit_lead = 0.1;           ///< hit error of the last prediction this long before it [s]
  /// Longest wait after the simulator finished for the last shot's scored predictions (the
  /// summary is written as soon as a prediction past its last scored instant arrived) [s].
  double settle = 5.0;
  std::string summary_json = "";   ///< summary JSON path ("" = none)
  std::string summary_table = "";  ///< summary table path ("" = none)
};
void declare(ScorerParams* p, ParamSet* set);

/// Loads the `~model` parameter (preset name or YAML path) into *model; on failure returns
/// false with "parameter ~model: <reason>" in *error.
bool loadModelParam(const std::string& name_or_path, physics::Model* model, std::string* error);
/// As above, then puts the model on the `~setup` (preset name or YAML path, contracts.md section
/// 12); a bad setup returns false with "parameter ~setup: <file:line: field: reason>".
bool loadModelParam(const std::string& name_or_path, const std::string& setup,
                    physics::Model* model, std::string* error);

}  // namespace bridge
}  // namespace topspin
