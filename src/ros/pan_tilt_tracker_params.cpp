#include "topspin/ros/pan_tilt_tracker_params.h"

#include <cmath>

namespace topspin {
namespace bridge {

void declare(PanTiltTrackerParams* p, ParamSet* s) {
  s->add("head", &p->head);
  s->add("frame", &p->frame);
  s->add("model", &p->model);
  s->add("rate_hz", &p->rate_hz, 1.0, 2000.0, "Hz");
  s->add("lambda", &p->lambda, 0.01, 1000.0, "1/s");
  s->add("pointing_gain", &p->pointing_gain, 0.01, 1000.0, "1/s");
  s->add("lost_after", &p->lost_after, 1e-3, 10.0, "s");
  s->add("pan_min", &p->pan_min, -M_PI, M_PI, "rad");
  s->add("pan_max", &p->pan_max, -M_PI, M_PI, "rad");
  s->add("tilt_min", &p->tilt_min, -M_PI / 2, M_PI / 2, "rad");
  s->add("tilt_max", &p->tilt_max, -M_PI / 2, M_PI / 2, "rad");
  s->add("velocity_max", &p->velocity_max, 0.01, 100.0, "rad/s");
  s->add("acceleration_max", &p->acceleration_max, 0.1, 1e4, "rad/s^2");
  s->add("latency", &p->latency, 0.0, 0.5, "s");
  s->add("prediction_timeout", &p->prediction_timeout, 1e-3, 10.0, "s");
  s->add("max_velocity_sigma", &p->max_velocity_sigma, 1e-3, 100.0, "m/s");
  s->add("max_prediction_px", &p->max_prediction_px, 1.0, 5000.0, "px");
  s->add("home_after", &p->home_after, 0.0, 100.0, "s");
  s->add("search_px", &p->search_px, 5.0, 5000.0, "px");
  s->add("ball_radius", &p->ball_radius, 0.005, 0.1, "m");
  s->add("home_x", &p->home_x, -20.0, 20.0, "m");
  s->add("home_y", &p->home_y, -20.0, 20.0, "m");
  s->add("home_z", &p->home_z, -5.0, 10.0, "m");
  s->add("max_error_px", &p->max_error_px, 0.1, 1000.0, "px");
}

vision::PanTiltServoConfig servoConfig(const PanTiltTrackerParams& p) {
  vision::PanTiltServoConfig c;
  c.lambda = p.lambda;
  c.pointing_gain = p.pointing_gain;
  c.lost_after = p.lost_after;
  c.period = 1.0 / p.rate_hz;
  return c;
}

vision::PanTiltLimits headLimits(const PanTiltTrackerParams& p) {
  vision::PanTiltLimits l;
  l.pan_min = p.pan_min;
  l.pan_max = p.pan_max;
  l.tilt_min = p.tilt_min;
  l.tilt_max = p.tilt_max;
  l.velocity_max = p.velocity_max;
  l.acceleration_max = p.acceleration_max;
  l.latency = p.latency;
  return l;
}

}  // namespace bridge
}  // namespace topspin
