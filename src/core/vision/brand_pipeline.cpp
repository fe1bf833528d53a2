#include "topspin/vision/brand_pipeline.h"

#include <cmath>

#include "topspin/vision/brand_pose.h"

namespace topspin {
namespace vision {

std::string BrandPipelineConfig::validate() const {
  if (!(ball_radius > 0 && std::isfinite(ball_radius))) return "ball_radius must be positive [m]";
  if (!(search_scale >= 1 && std::isfinite(search_scale))) return "search_scale must be at least 1 [-]";
  if (!(search_margin_px >= 0 && std::isfinite(search_margin_px)))
    return "search_margin_px must be non-negative [px]";
  if (!(pixel_sigma > 0 && std::isfinite(pixel_sigma))) return "pixel_sigma must be positive [px]";
  return recognition.validate();
}

BrandPipeline::BrandPipeline(const BrandPipelineConfig& config)
    : config_(config), recognizer_(config.recognition) {}

void BrandPipeline::reset() { recognizer_.reset(); }

BrandPipelineResult BrandPipeline::process(const cv::Mat& gray, const LongLensIntrinsics& K,
                                           const Eigen::Isometry3d& T_table_cam,
                                           const Eigen::Vector3d& p_table) {
  BrandPipelineResult out;
  // Locate the ball near the pixel of the position system's ball.
  const Eigen::Vector3d pc = T_table_cam.inverse() * p_table;
  if (!pc.allFinite() || !(pc.z() > 3 * config_.ball_radius)) {
    out.note = "ball behind or at the camera";
    return out;
  }
  const Eigen::Vector2d guess = K.project(pc);
  const double r_px = K.fx * config_.ball_radius / pc.z();
  if (!vision::locateBall(gray, {guess.x(), guess.y(), r_px},
                          config_.search_scale * r_px + config_.search_margin_px, &out.ball)) {
    recognizer_.reset();
    out.note = "ball not located";
    return out;
  }
  out.located = true;
  // Recognise the brand (001 eq 1-6).
  out.detection = recognizer_.process(gray, out.ball);
  if (!out.detection.found) {
    out.note = out.detection.reason;
    return out;
  }
  // The pose (001 eq 7-12) with D from the position system (eq 8), then the ball frame (eq 16).
  const double D = (p_table - T_table_cam.translation()).norm();
  const Eigen::Vector3d ball_cam = ballCentreInCamera(K, out.ball.u, out.ball.v, D);
  const auto on = brandOnSphere(K, ball_cam, out.detection.u, out.detection.v, config_.ball_radius);
  if (!on) {
    out.note = "brand ray misses the ball";
    return out;
  }
  out.sample = BrandSample{brandInBallFrame(T_table_cam.linear(), on->p_c), out.detection.confidence};
  // Its covariance from the pose-error model (the brand's offset from the ball centre in pixels).
  out.sample.cov = readingCovariance(on->p_c, ball_cam, out.ball.radius, config_.pixel_sigma,
                                     T_table_cam.linear());
  out.read = out.sample.dir.allFinite();
  out.note = out.read ? "brand read" : "brand direction not finite";
  return out;
}

}  // namespace vision
}  // namespace topspin
