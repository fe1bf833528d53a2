#include "topspin/ros/prediction_params.h"

namespace topspin {
namespace bridge {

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
  s->add("output_queue", &p->output_queue, 1, 100000);
  s->add("spin_timeout", &p->spin_timeout, 0.0, 10.0, "s");
  s->add("silent_timeout", &p->silent_timeout, 0.01, 60.0, "s");
  s->add("use_rebound_parameters", &p->use_rebound_parameters);
  s->add("bounce_hypotheses", &e.bounce_hypotheses);
  s->add("hypothesis_velocity_sigma", &e.hypothesis_velocity_sigma, 0.01, 10.0, "m/s");
  // io::StampGate (issue 20); checkStampGate() checks the three together after reading.
  s->add("max_future_s", &p->stamps.max_future_s, 0.001, 3600.0, "s");
  s->add("order_reset_s", &p->stamps.order_reset_s, 0.01, 1e6, "s");
  s->add("max_lag_s", &p->stamps.max_lag_s, 0.001, 3600.0, "s");
  s->add("max_input_lag_s", &p->max_input_lag_s, 0.001, 3600.0, "s");
}

estimation::PredictionRequest predictionRequest(const PredictionParams& p) {
  estimation::PredictionRequest r = p.request;
  r.plane.axis =
      p.hit_plane_axis == "z" ? physics::HitPlane::Axis::kZ : physics::HitPlane::Axis::kX;
  return r;
}

}  // namespace bridge
}  // namespace topspin
