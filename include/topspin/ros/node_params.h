/// @file The parameters of each nodelet: one struct whose member initialisers are the defaults
/// (the one place they live; config/*.yaml documents them and a test checks they agree) and one
/// declare() that binds them into a ParamSet with ranges and units.
#pragma once

#include <string>

#include "topspin/estimation/bounce_detector.h"
#include "topspin/estimation/ekf.h"
#include "topspin/estimation/predictor.h"
#include "topspin/estimation/rebound_learner.h"
#include "topspin/eval/prediction_score.h"
#include "topspin/physics/model.h"
#include "topspin/physics/setup.h"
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

/// The core's EkfConfig with the two values the nodelet runs differently: spin_as_state true
/// (the spin from the trajectory, as the demo and eval::FilterBounceConfig run it) and
/// spin_input_prior true (with spin_as_state false, the `spin` input is the prior of ω in the
/// state). The core keeps both false, the spin a fixed input: the EKF's unit tests,
/// `estimate --method ekf` and the accuracy benches (their figures in docs/results/) feed it
/// the spin.
inline estimation::EkfConfig predictionEkfDefaults() {
  estimation::EkfConfig c;
  c.spin_as_state = true;
  c.spin_input_prior = true;
  return c;
}
/// The core's PredictionRequest with the nodelet's RK4 step 0.005 s (the core's 0.01 s is what
/// the offline scorers, the benches and `predict` use, their figures in docs/results/).
inline estimation::PredictionRequest predictionRequestDefaults() {
  estimation::PredictionRequest r;
  r.integration_dt = 0.005;
  return r;
}

/// topspin/TrajectoryPrediction (config/prediction.yaml).
struct PredictionParams {
  std::string model = "topspin";  ///< flight/rebound model: preset name or YAML file
  std::string setup = "ittf";     ///< the lab's table and net: ittf | no_net | YAML file
  std::string frame = "table";    ///< frame the filter runs in; observations must be in it
  /// The filter: estimation::EkfConfig itself, read straight into (accel_noise, spin_noise,
  /// gate_chi2, spin_as_state, spin_input_prior, init_velocity_sigma, init_spin_sigma, max_gap,
  /// max_consecutive_rejections, bounce_hypotheses, hypothesis_velocity_sigma; the rest at the
  /// core's values). Defaults the core's, but for spin_as_state and spin_input_prior: see
  /// predictionEkfDefaults().
  estimation::EkfConfig ekf = predictionEkfDefaults();
  /// The prediction: estimation::PredictionRequest itself (horizon, arc_dt, integration_dt,
  /// net_sigma_floor, hit_plane_value; its plane's axis from hit_plane_axis by
  /// predictionRequest()). Defaults the core's, but for integration_dt: see
  /// predictionRequestDefaults().
  estimation::PredictionRequest request = predictionRequestDefaults();
  std::string hit_plane_axis = "x";    ///< x | z (request.plane.axis)
  int min_track_length = 5;       ///< observations in a flight before predicting [-]
  double spin_timeout = 0.3;      ///< a spin older than this is not used [s]
  double silent_timeout = 1.0;    ///< warn when no observation arrives for this long [s]
  bool use_rebound_parameters = true;  ///< apply /topspin/rebound/parameters to the model
  io::StampGateConfig stamps;     ///< stamp gate of observation and spin (io::StampGate)
};
void declare(PredictionParams* p, ParamSet* set);
/// The prediction request the parameters describe (request with the axis of hit_plane_axis).
estimation::PredictionRequest predictionRequest(const PredictionParams& p);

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

/// Loads the `~model` parameter (preset name or YAML path) into *model; on failure returns
/// false with "parameter ~model: <reason>" in *error.
bool loadModelParam(const std::string& name_or_path, physics::Model* model, std::string* error);
/// As above, then puts the model on the `~setup` (preset name or YAML path, contracts.md section
/// 12); a bad setup returns false with "parameter ~setup: <file:line: field: reason>".
bool loadModelParam(const std::string& name_or_path, const std::string& setup,
                    physics::Model* model, std::string* error);

}  // namespace bridge
}  // namespace topspin
