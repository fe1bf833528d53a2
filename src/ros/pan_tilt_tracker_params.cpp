#include "topspin/ros/pan_tilt_tracker_params.h"

#include <cmath>

namespace topspin {
namespace bridge {

void declare(PanTiltTrackerParams* p, ParamSet* s) {
  s->add("head", &p->head);
  s->add("frame", &p->frame);
  s->add("model", &p->model);
  s->add("setup", &p->setup);
  s->add("rate_hz", &p->rate_hz, 1.0, 2000.0, "Hz");
  s->add("lambda", &p->tracker.servo.lambda, 0.01, 1000.0, "1/s");
  s->add("pointing_gain", &p->tracker.servo.pointing_gain, 0.01, 1000.0, "1/s");
  s->add("lost_after", &p->tracker.servo.lost_after, 1e-3, 10.0, "s");
  s->add("heads_ns", &p->heads_ns);
  s->add("image_rate_gain", &p->tracker.servo.image_rate_gain, 0.0, 2.0, "-");
  s->add("preview_periods", &p->tracker.servo.preview_periods, 0, 10);
  s->add("prediction_timeout", &p->tracker.prediction_timeout, 1e-3, 10.0, "s");
  s->add("max_velocity_sigma", &p->tracker.max_velocity_sigma, 1e-3, 100.0, "m/s");
  s->add("max_prediction_px", &p->tracker.max_prediction_px, 1.0, 5000.0, "px");
  s->add("home_after", &p->tracker.home_after, 0.0, 100.0, "s");
  s->add("search_px", &p->tracker.search_px, 5.0, 5000.0, "px");
  s->add("ball_radius", &p->tracker.ball_radius, 0.005, 0.1, "m");
  s->add("home_x", &p->tracker.home.x(), -20.0, 20.0, "m");
  s->add("home_y", &p->tracker.home.y(), -20.0, 20.0, "m");
  s->add("home_z", &p->tracker.home.z(), -5.0, 10.0, "m");
  s->add("max_error_px", &p->max_error_px, 0.1, 1000.0, "px");
  // io::StampGate (issue 20); checkStampGate() checks the three together after reading.
  s->add("max_future_s", &p->stamps.max_future_s, 0.001, 3600.0, "s");
  s->add("order_reset_s", &p->stamps.order_reset_s, 0.01, 1e6, "s");
  s->add("max_lag_s", &p->stamps.max_lag_s, 0.001, 3600.0, "s");
}

pantilt::TrackerConfig trackerConfig(const PanTiltTrackerParams& p) {
  pantilt::TrackerConfig c = p.tracker;
  c.servo.period = 1.0 / p.rate_hz;
  return c;
}

}  // namespace bridge
}  // namespace topspin
