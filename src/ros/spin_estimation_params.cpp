#include "topspin/ros/spin_estimation_params.h"

#include <algorithm>

namespace topspin {
namespace bridge {

void declare(SpinEstimationParams* p, ParamSet* s) {
  s->add("cameras", &p->cameras);
  s->add("frame", &p->frame);
  s->add("frame_tolerance", &p->frame_tolerance, 1e-5, 0.05, "s");
  s->add("state_timeout", &p->state_timeout, 1e-3, 10.0, "s");
  s->add("prior_timeout", &p->prior_timeout, 1e-3, 10.0, "s");
  vision::BrandRecognitionConfig& r = p->pipeline.recognition;
  s->add("ball_radius", &p->pipeline.ball_radius, 0.005, 0.1, "m");
  s->add("threshold", &r.threshold, 0.5, 200.0, "grey levels");
  s->add("relative_threshold", &r.relative_threshold, 0.0, 0.95, "-");
  s->add("alpha", &r.alpha, 0.0, 1.0, "-");
  s->add("min_confidence", &r.min_confidence, 0.0, 0.99, "-");
  s->add("min_frames", &p->spin.min_frames, 3, 1000);
  s->add("brand_angular_radius", &r.brand_angular_radius, 0.0, 1.19, "rad");
  s->add("max_rate", &p->spin.max_rate, 10.0, 5000.0, "rad/s");
  s->add("prior_from_state", &p->prior_from_state);
  s->add("setup", &p->setup);
  s->add("tf_queue", &p->tf_queue, 1, 100);
  // io::StampGate (issue 20); checkStampGate() checks the three together after reading.
  s->add("max_future_s", &p->stamps.max_future_s, 0.001, 3600.0, "s");
  s->add("order_reset_s", &p->stamps.order_reset_s, 0.01, 1e6, "s");
  s->add("max_lag_s", &p->stamps.max_lag_s, 0.001, 3600.0, "s");
}

vision::BrandSpinConfig brandSpinConfig(const SpinEstimationParams& p) {
  vision::BrandSpinConfig c = p.spin;
  c.min_confidence = std::min(c.min_confidence, p.pipeline.recognition.min_confidence);
  return c;
}

}  // namespace bridge
}  // namespace topspin
