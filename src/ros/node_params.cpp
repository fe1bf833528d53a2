#include "topspin/ros/node_params.h"

#include <exception>

namespace topspin {
namespace bridge {

void declare(SimulatorParams* p, ParamSet* s) {
  s->add("model", &p->model);
  s->add("setup", &p->setup);
  s->add("frame", &p->frame);
  s->add("shots", &p->shots.shots, 0, 1000000);
  s->add("seed", &p->seed, 0, 2147483647);
  s->add("speed_min", &p->shots.speed_min, 0.5, 40.0, "m/s");
  s->add("speed_max", &p->shots.speed_max, 0.5, 40.0, "m/s");
  s->add("spin_min", &p->shots.spin_min, 0.0, 2000.0, "rad/s");
  s->add("spin_max", &p->shots.spin_max, 0.0, 2000.0, "rad/s");
  s->add("spin_axes", &p->shots.spin_axes, {"any", "topback", "none"});
  s->add("serve_fraction", &p->shots.serve_fraction, 0.0, 1.0, "-");
  s->add("rate_hz", &p->measurement.rate_hz, 1.0, 10000.0, "Hz");
  s->add("noise_sigma", &p->measurement.noise_sigma, 0.0, 0.5, "m");
  s->add("drop_prob", &p->measurement.drop_prob, 0.0, 0.99, "-");
  s->add("outlier_prob", &p->measurement.outlier_prob, 0.0, 0.99, "-");
  s->add("outlier_sigma", &p->measurement.outlier_sigma, 0.0, 5.0, "m");
  s->add("tail_s", &p->measurement.tail_s, 0.0, 1.0, "s");
  s->add("gap_s", &p->gap_s, 0.0, 60.0, "s");
  s->add("start_delay", &p->start_delay, 0.0, 60.0, "s");
  s->add("wait_for_start", &p->wait_for_start);
  s->add("publish_spin", &p->publish_spin);
  // May be empty (no camera frames); a non-empty path is checked when it is opened.
  s->add("cameras_file", &p->cameras_file, {}, true);
  s->add("render_images", &p->render_images);
  s->add("render_pantilt", &p->render_pantilt);
  s->add("return_lead", &p->returns.lead, 0.0, 2.0, "s");
  s->add("return_angle_sigma", &p->returns.angle_sigma, 0.0, 0.5, "rad");
  s->add("return_speed_sigma", &p->returns.speed_sigma, 0.0, 5.0, "m/s");
}

void simulatorConfigs(const SimulatorParams& p, sim::ShotConfig* shots,
                      sim::ReturnExecutionConfig* returns) {
  *shots = p.shots;
  shots->seed = static_cast<std::uint64_t>(p.seed);
  *returns = p.returns;
  returns->seed = static_cast<std::uint64_t>(p.seed) * 7919ULL + 11;
}

void declare(PredictionParams* p, ParamSet* s) {
  estimation::EkfConfig& e = p->ekf;
  estimation::PredictionRequest& r = p->request;
  s->add("model", &p->model);
  s->add("setup", &p->setup);
  s->add("net_sigma_floor", &r.net_sigma_floor, 0.0, 0.5, "m");
  s->add("frame", &p->frame);
  s->add("accel_noise", &e.accel_noise, 0.01, 100.0, "m/s^2/sqrt(Hz)");
  s->add("spin_noise", &e.spin_noise, 0.0, 1000.0, "rad/s/sqrt(s)");
  s->add("gate_chi2", &e.gate_chi2, 1.0, 1000.0, "-");
  s->add("spin_as_state", &e.spin_as_state);
  s->add("spin_input_prior", &e.spin_input_prior);
  s->add("init_velocity_sigma", &e.init_velocity_sigma, 0.01, 100.0, "m/s");
  s->add("init_spin_sigma", &e.init_spin_sigma, 0.01, 5000.0, "rad/s");
  s->add("max_gap", &e.max_gap, 0.001, 10.0, "s");
  s->add("max_consecutive_rejections", &e.max_consecutive_rejections, 1, 1000);
  s->add("hit_plane_axis", &p->hit_plane_axis, {"x", "z"});
  s->add("hit_plane_value", &r.plane.value, -3.0, 3.0, "m");
  s->add("horizon", &r.horizon, 0.05, 10.0, "s");
  s->add("arc_dt", &r.arc_dt, 0.001, 1.0, "s");
  s->add("integration_dt", &r.integration_dt, 0.0001, 0.1, "s");
  s->add("min_track_length", &p->min_track_length, 1, 1000);
  s->add("spin_timeout", &p->spin_timeout, 0.0, 10.0, "s");
  s->add("silent_timeout", &p->silent_timeout, 0.01, 60.0, "s");
  s->add("use_rebound_parameters", &p->use_rebound_parameters);
  s->add("bounce_hypotheses", &e.bounce_hypotheses);
  s->add("hypothesis_velocity_sigma", &e.hypothesis_velocity_sigma, 0.01, 10.0, "m/s");
  // io::StampGate (issue 20); checkStampGate() checks the three together after reading.
  s->add("max_future_s", &p->stamps.max_future_s, 0.001, 3600.0, "s");
  s->add("order_reset_s", &p->stamps.order_reset_s, 0.01, 1e6, "s");
  s->add("max_lag_s", &p->stamps.max_lag_s, 0.001, 3600.0, "s");
}

estimation::PredictionRequest predictionRequest(const PredictionParams& p) {
  estimation::PredictionRequest r = p.request;
  r.plane.axis =
      p.hit_plane_axis == "z" ? physics::HitPlane::Axis::kZ : physics::HitPlane::Axis::kX;
  return r;
}

void declare(ReboundNodeParams* p, ParamSet* s) {
  s->add("model", &p->model);
  s->add("setup", &p->setup);
  s->add("rebound_kind", &p->rebound_kind,
         {"sliding_rolling", "chen_friction", "zhang_linear", "chen_linear"});
  s->add("min_samples", &p->learner.min_samples, 1, 100000);
  s->add("max_samples", &p->learner.max_samples, 1, 100000);
  s->add("fit_spin_rows", &p->learner.fit_spin_rows);
  s->add("prior_weight", &p->learner.prior_weight, 0.0, 1000.0, "-");
  s->add("max_contact_height", &p->detector.max_contact_height, 0.001, 0.999, "m");
  s->add("settle_states", &p->detector.settle_states, 1, 1000);
  s->add("max_gap", &p->detector.max_gap, 0.001, 9.99, "s");
}

void declare(ScorerParams* p, ParamSet* s) {
  s->add("bounce_lead", &p->scoring.bounce_lead, 0.0, 5.0, "s");
  s->add("hit_lead", &p->scoring.hit_lead, 0.0, 5.0, "s");
  s->add("settle", &p->settle, 0.0, 60.0, "s");
  s->add("summary_json", &p->summary_json, {}, true);
  s->add("summary_table", &p->summary_table, {}, true);
}

bool loadModelParam(const std::string& name_or_path, physics::Model* model, std::string* error) {
  try {
    *model = physics::loadModel(name_or_path);
  } catch (const std::exception& e) {
    *error = std::string("parameter ~model: ") + e.what();
    return false;
  }
  return true;
}

bool loadModelParam(const std::string& name_or_path, const std::string& setup,
                    physics::Model* model, std::string* error) {
  if (!loadModelParam(name_or_path, model, error)) return false;
  try {
    model->table = physics::applySetup(physics::loadSetup(setup), model->table);
  } catch (const std::exception& e) {
    *error = std::string("parameter ~setup: ") + e.what();
    return false;
  }
  const std::string err = physics::validate(*model);
  if (!err.empty()) {
    *error = "parameter ~setup '" + setup + "': the model on it is invalid: " + err;
    return false;
  }
  return true;
}

}  // namespace bridge
}  // namespace topspin
