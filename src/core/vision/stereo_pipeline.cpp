#include "topspin/vision/stereo_pipeline.h"

#include <chrono>
#include <cmath>
#include <limits>
#include <opencv2/imgproc.hpp>

namespace topspin {
namespace vision {

const char* toString(FrameStatus s) {
  switch (s) {
    case FrameStatus::kObservation: return "observation";
    case FrameStatus::kNoBall: return "no ball";
    case FrameStatus::kAmbiguous: return "ambiguous";
    case FrameStatus::kBadImage: return "bad image";
    case FrameStatus::kLearning: return "learning background";
    case FrameStatus::kGated: return "gated";
    case FrameStatus::kOutOfOrder: return "out of order";
  }
  return "?";
}

std::string validate(const PipelineParams& p) {
  std::string e = validate(p.detector);
  if (!e.empty()) return "detector: " + e;
  if (!(p.pixel_sigma > 0.0 && p.pixel_sigma < 100.0)) return "pixel_sigma must be in (0, 100) px";
  if (!(p.max_track_gap_s > 0.0)) return "max_track_gap_s must be > 0";
  if (!(p.triangulation.max_reprojection_px > 0.0)) return "max_reprojection_px must be > 0";
  return "";
}

StereoPipeline::StereoPipeline(std::vector<Camera> cameras, PipelineParams params)
    : cameras_(std::move(cameras)), params_(params) {
  const std::string e = validate(params_);
  if (!e.empty()) throw std::invalid_argument("stereo pipeline: " + e);
  if (cameras_.size() < 2) throw std::invalid_argument("stereo pipeline: need >= 2 cameras");
  for (std::size_t i = 0; i < cameras_.size(); ++i) detectors_.emplace_back(params_.detector);
}

void StereoPipeline::setCameraPose(std::size_t i, const Eigen::Isometry3d& T) {
  cameras_.at(i).setPose(T);
}

void StereoPipeline::setCamera(std::size_t i, const Camera& camera) {
  Camera& c = cameras_.at(i);
  if (camera.width() != c.width() || camera.height() != c.height())
    detectors_[i].resetBackground();
  c = camera;
  resetTrack();
}

void StereoPipeline::setBackground(std::size_t i, const cv::Mat& bgr) {
  detectors_.at(i).setBackground(bgr);
}

void StereoPipeline::resetTrack() { track_.clear(); }

void StereoPipeline::updateBackgrounds() {
  for (std::size_t i = 0; i < pending_.size() && i < detectors_.size(); ++i)
    if (!pending_[i].first.empty()) detectors_[i].learn(pending_[i].first, pending_[i].second);
  pending_.clear();
}

bool StereoPipeline::predict(double stamp, Eigen::Vector3d* p) const {
  if (track_.empty() || stamp - track_.back().stamp > params_.max_track_gap_s) return false;
  const Observation& b = track_.back();
  const double dt = stamp - b.stamp;
  Eigen::Vector3d v = Eigen::Vector3d::Zero();
  if (track_.size() == 2 && b.stamp > track_[0].stamp)
    v = (b.position - track_[0].position) / (b.stamp - track_[0].stamp);
  // Ballistic extrapolation; the region of interest absorbs drag, spin and bounces.
  *p = b.position + v * dt + Eigen::Vector3d(0, 0, -0.5 * 9.81 * dt * dt);
  return true;
}

FrameResult StereoPipeline::process(double stamp, const std::vector<cv::Mat>& images,
                                    const std::vector<std::string>& encodings) {
  FrameResult r;
  pending_.clear();  // an update not applied by now may read freed images
  const std::size_t n = cameras_.size();
  r.detections.resize(n);
  if (images.size() != n || encodings.size() != n) {
    r.status = FrameStatus::kBadImage;
    r.message = "got " + std::to_string(images.size()) + " images for " + std::to_string(n) +
                " cameras";
    return r;
  }
  if (!std::isfinite(stamp) || stamp <= last_stamp_) {
    r.status = FrameStatus::kOutOfOrder;
    r.message = "stamp " + std::to_string(stamp) + " is not after the previous one";
    return r;
  }
  for (std::size_t i = 0; i < n; ++i) {
    const std::string e =
        checkImage(images[i], encodings[i], cameras_[i].width(), cameras_[i].height());
    if (!e.empty()) {
      r.status = FrameStatus::kBadImage;
      r.message = "camera " + cameras_[i].name() + ": " + e;
      return r;
    }
  }
  last_stamp_ = stamp;
  using Clock = std::chrono::steady_clock;
  const auto seconds = [](Clock::time_point a, Clock::time_point b) {
    return std::chrono::duration<double>(b - a).count();
  };
  const Clock::time_point t_start = Clock::now();
  Eigen::Vector3d predicted;
  const bool have_prediction = params_.use_roi && predict(stamp, &predicted);
  std::vector<View> views;
  std::vector<int> cams;
  int multiple = 0, learning = 0;
  std::string multiple_names;
  for (std::size_t i = 0; i < n; ++i) {
    cv::Mat bgr = images[i];
    if (encodings[i] == "rgb8") cv::cvtColor(images[i], bgr, cv::COLOR_RGB2BGR);
    Eigen::Vector2d px;
    const bool roi = have_prediction && cameras_[i].project(predicted, &px);
    r.detections[i] = detectors_[i].detect(bgr, roi ? &px : nullptr, !params_.defer_background);
    const DetectResult& d = r.detections[i];
    if (params_.defer_background) {
      pending_.resize(n);
      pending_[i] = {bgr, d};
    }
    if (d.used_roi) ++r.roi_hits;
    if (d.full_frame) ++r.full_frame_searches;
    if (d.status == DetectStatus::kLearning) ++learning;
    if (d.status == DetectStatus::kMultiple) {
      ++multiple;
      multiple_names += (multiple_names.empty() ? "" : ", ") + cameras_[i].name();
    }
    if (d.status != DetectStatus::kFound) continue;
    View v;
    v.camera = &cameras_[i];
    v.pixel = d.candidates[0].centre;
    v.sigma_px = params_.pixel_sigma;
    views.push_back(v);
    cams.push_back(static_cast<int>(i));
  }
  const Clock::time_point t_detected = Clock::now();
  r.detect_s = seconds(t_start, t_detected);
  if (learning > 0) {
    r.status = FrameStatus::kLearning;
    r.message = "learning the background model";
    return r;
  }
  if (views.size() < 2) {
    r.status = multiple > 0 ? FrameStatus::kAmbiguous : FrameStatus::kNoBall;
    r.message = multiple > 0 ? "more than one ball candidate in " + multiple_names
                             : "ball found in " + std::to_string(views.size()) + " of " +
                                   std::to_string(n) + " cameras";
    if (multiple == 0) resetTrack();
    return r;
  }
  const Triangulation t = triangulate(views, params_.triangulation);
  r.triangulate_s = seconds(t_detected, Clock::now());
  if (!t.ok) {
    r.status = FrameStatus::kGated;
    r.message = "triangulation rejected: " + t.message;
    resetTrack();
    return r;
  }
  Observation& o = r.observation;
  o.stamp = stamp;
  o.position = t.position;
  o.covariance = t.covariance;
  o.rms_reprojection_px = t.rms_reprojection_px;
  o.pixels.assign(n, Eigen::Vector2d::Constant(std::numeric_limits<double>::quiet_NaN()));
  for (int k : t.used) {
    o.cameras.push_back(cams[k]);
    o.pixels[cams[k]] = views[k].pixel;
  }
  r.status = FrameStatus::kObservation;
  track_.push_back(o);
  if (track_.size() > 2) track_.erase(track_.begin());
  return r;
}

}  // namespace vision
}  // namespace topspin
