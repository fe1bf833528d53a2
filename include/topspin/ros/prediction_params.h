/// @file Parameters of topspin/TrajectoryPrediction (config/prediction.yaml).
/// The member initialisers are the defaults (the one place they live; the YAML documents
/// them and test_config_defaults checks they agree); declare() binds them into a ParamSet with
/// ranges and units.
#pragma once

#include <string>

#include "topspin/estimation/ekf.h"
#include "topspin/estimation/predictor.h"
#include "topspin/io/stamp_gate.h"
#include "topspin/ros/param_set.h"

namespace topspin {
namespace bridge {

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
  /// Outgoing queue of `state` and `prediction` per subscriber [messages]: a subscriber that
  /// falls further behind loses the oldest (roscpp drops them; a robot wants the newest).
  int output_queue = 100;
  io::StampGateConfig stamps;     ///< stamp gate of observation and spin (io::StampGate)
  /// No prediction is published from an observation further behind this node's clock
  /// (sim-time aware; io::FreshnessGate, issue 19: the backlog after a link outage) [s].
  double max_input_lag_s = 0.1;
};
void declare(PredictionParams* p, ParamSet* set);
/// The prediction request the parameters describe (request with the axis of hit_plane_axis).
estimation::PredictionRequest predictionRequest(const PredictionParams& p);

}  // namespace bridge
}  // namespace topspin
