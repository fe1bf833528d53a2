#include "topspin/ros/stereo_params.h"

namespace topspin {
namespace bridge {

void declare(StereoParams* p, ParamSet* s) {
  s->add("cameras_file", &p->cameras_file, {}, true);  // required; checked by the nodelet
  s->add("frame", &p->frame);
  s->add("approximate_sync", &p->approximate_sync);
  s->add("queue_size", &p->queue_size, 1, 1000);
  s->add("max_interval", &p->max_interval, 0.0, 1.0, "s");
  s->add("pixel_sigma", &p->pipeline.pixel_sigma, 0.01, 100.0, "px");
  s->add("max_reprojection_px", &p->pipeline.triangulation.max_reprojection_px, 0.1, 1000.0, "px");
  s->add("roi_half_size", &p->pipeline.detector.roi_half_size, 4, 10000);
  s->add("use_roi", &p->pipeline.use_roi);
  s->add("camera_timeout", &p->camera_timeout, 0.01, 60.0, "s");
  // io::StampGate (issue 20); checkStampGate() checks the three together after reading.
  s->add("max_future_s", &p->stamps.max_future_s, 0.001, 3600.0, "s");
  s->add("order_reset_s", &p->stamps.order_reset_s, 0.01, 1e6, "s");
  s->add("max_lag_s", &p->stamps.max_lag_s, 0.001, 3600.0, "s");
}

std::string fromMsg(const sensor_msgs::CameraInfo& m, vision::CameraInfo* out) {
  vision::CameraInfo c;
  c.width = static_cast<int>(m.width);
  c.height = static_cast<int>(m.height);
  c.distortion_model = m.distortion_model.empty() ? "plumb_bob" : m.distortion_model;
  c.D = m.D;
  if (c.D.empty()) c.D.assign(5, 0.0);  // no distortion given: an ideal pinhole
  for (int i = 0; i < 9; ++i) {
    c.K(i / 3, i % 3) = m.K[i];
    c.R(i / 3, i % 3) = m.R[i];
  }
  for (int i = 0; i < 12; ++i) c.P(i / 4, i % 4) = m.P[i];
  if (c.R.isZero()) c.R.setIdentity();  // an uncalibrated R of zeros means "none"
  const std::string err = vision::validate(c);
  if (!err.empty()) return "camera_info: " + err;
  *out = c;
  return "";
}

sensor_msgs::CameraInfo toMsg(const vision::CameraInfo& c, const std::string& frame_id) {
  sensor_msgs::CameraInfo m;
  m.header.frame_id = frame_id;
  m.width = static_cast<unsigned>(c.width);
  m.height = static_cast<unsigned>(c.height);
  m.distortion_model = c.distortion_model;
  m.D = c.D;
  for (int i = 0; i < 9; ++i) {
    m.K[i] = c.K(i / 3, i % 3);
    m.R[i] = c.R(i / 3, i % 3);
  }
  for (int i = 0; i < 12; ++i) m.P[i] = c.P(i / 4, i % 4);
  return m;
}

}  // namespace bridge
}  // namespace topspin
