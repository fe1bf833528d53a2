/// @file Ball detection in one camera image (001 section II position vision): colour gate and
/// a running-average background model (in the spirit of 001 eq (5)-(6)), connected
/// components, a circularity check tolerant of motion blur, a sub-pixel centre, and a region
/// of interest around a predicted position with a full-frame fallback.
#pragma once

#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

namespace topspin {
namespace vision {

struct DetectorParams {
  double min_diff = 30.0;            ///< |I - B| summed over B, G, R to be foreground [DN]
  double min_red_minus_blue = 40.0;  ///< colour gate for an orange ball: R - B [DN]
  double noise_floor = 12.0;         ///< difference that weighs nothing in the centre [DN]
  int min_area_px = 3;               ///< smallest blob [px]
  int max_area_px = 4000;            ///< largest blob [px]
  double min_fill = 0.5;             ///< blob area / area of its moment ellipse [-]
  double max_aspect = 4.0;           ///< major / minor axis (motion blur elongates) [-]
  int fill_check_min_area_px = 12;   ///< smaller blobs are too coarse for the fill check [px]
  double background_alpha = 0.05;    ///< running-average update rate (001 eq (6)'s alpha) [-]
  int background_every = 4;          ///< update the background every this many frames [-]
  int roi_half_size = 40;            ///< half side of the region of interest [px]
  Eigen::Vector3d ball_bgr{0.06, 0.42, 0.95};  ///< ball colour (B, G, R; any scale) [-]
  double min_coverage = 0.06;        ///< coverage below this weighs nothing (noise) [-]
};

/// "" when fine, else a sentence naming the bad field.
std::string validate(const DetectorParams& p);

/// One ball candidate in an image.
struct Detection {
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();  ///< sub-pixel centre, distorted image [px]
  int area_px = 0;          ///< foreground pixels [px]
  double radius_px = 0.0;   ///< equivalent radius sqrt(area / pi) [px]
  double aspect = 1.0;      ///< major / minor axis of the moment ellipse [-]
  double fill = 1.0;        ///< area / moment-ellipse area [-]
};

enum class DetectStatus { kFound, kNone, kMultiple, kBadImage, kLearning };
const char* toString(DetectStatus s);

struct DetectResult {
  DetectStatus status = DetectStatus::kNone;
  std::vector<Detection> candidates;  ///< every blob that passed the checks
  bool used_roi = false;              ///< the answer came from the region of interest
  bool full_frame = false;            ///< the whole image was searched (no ROI, or ROI empty)
  std::string message;                ///< why, when not kFound
};

/// "" when `image` is usable (non-empty 8-bit, 3-channel, the calibrated size, encoding
/// "bgr8" or "rgb8"), else a sentence naming the problem.
std::string checkImage(const cv::Mat& image, const std::string& encoding, int width, int height);

/// Detector for one camera; keeps that camera's background model. Not thread-safe.
class BallDetector {
 public:
  explicit BallDetector(DetectorParams params = {});
  const DetectorParams& params() const { return params_; }
  /// Replaces the background model by `bgr` (an image of the empty scene, BGR8).
  void setBackground(const cv::Mat& bgr);
  bool hasBackground() const { return !background_.empty(); }
  void resetBackground();

  /// Finds the ball in a BGR8 image. With `predicted`, searches the region of interest first
  /// and falls back to the full frame when it holds no candidate. Without a background, the
  /// frame becomes the background and the status is kLearning. With `learn`, updates the
  /// background (outside the candidates) every `background_every` calls; without, the caller
  /// passes the image and the result to learn() later (off the latency path).
  DetectResult detect(const cv::Mat& bgr, const Eigen::Vector2d* predicted = nullptr,
                      bool learn = true);
  /// The background update of a detect(..., learn = false) call: the same image, its result.
  void learn(const cv::Mat& bgr, const DetectResult& result);

 private:
  std::vector<Detection> search(const cv::Mat& bgr, const cv::Rect& region) const;
  void updateBackground(const cv::Mat& bgr, const std::vector<Detection>& exclude);
  DetectorParams params_;
  cv::Mat background_;    ///< CV_32FC3 running average
  cv::Mat background8_;   ///< its 8-bit copy for fast differences
  long frames_ = 0;
};

}  // namespace vision
}  // namespace topspin
