/// @file Brand (logo) recognition on the long-lens image of the ball (001 section III.B): the
/// ball crop is normalised to a fixed size, differenced against an adaptive background of the
/// plain ball (eq 5-6), thresholded, and the largest blob is verified by its contour (size,
/// solidity, and an elongation that foreshortening alone explains: a motion-blurred smear is
/// refused). The confidence falls with the brand's distance from the ball's centre. Near the
/// limb, where the search disc cuts the blob, the brand centre comes from a fit of the blob's
/// visible rim to the printed disc's known size.
#pragma once

#include <string>

#include <opencv2/core.hpp>

namespace topspin {
namespace vision {

/// The ball in a full image: centre and apparent radius [px].
struct BallImage {
  double u = 0.0, v = 0.0;  ///< centre [px]
  double radius = 0.0;      ///< apparent radius [px]
  double roundness = 1.0;   ///< silhouette area over its enclosing circle's [-] (blur < 1)
};

/// Locates the bright ball near `guess` (within `search` [px]): threshold just above the
/// region's border level, largest outer contour, its minimum enclosing circle. Returns false when no ball-like blob.
bool locateBall(const cv::Mat& gray, const BallImage& guess, double search, BallImage* found);

struct BrandRecognitionConfig {
  int crop_size = 61;             ///< normalised crop side [px] (001: 61 x 61)
  double alpha = 0.5;             ///< background update rate α of 001 eq (6) (120 fps) [-]
  double threshold = 12.0;        ///< smallest T_r of 001 eq (5) [grey levels]
  double relative_threshold = 0.3;  ///< T_r(x, y) >= this share of I_bk(x, y) [-]
  double disc_fraction = 0.92;    ///< search inside this share of the ball radius [-]
  double min_area = 12.0;         ///< smallest brand blob in the crop [px^2]
  double max_area_fraction = 0.3; ///< largest brand blob as a share of the ball disc [-]
  double min_solidity = 0.75;     ///< blob area over its convex hull's [-]
  double max_blur_ratio = 3.5;    ///< refused when the blob is this much more elongated than
                                  ///< foreshortening predicts (motion blur) [-]
  double min_confidence = 0.4;    ///< detections below this confidence (66.4 deg from the
                                  ///< line of sight) are refused [-]
  double min_roundness = 0.85;    ///< a less round ball silhouette is motion-blurred [-]
  /// Half-angle of the printed brand disc seen from the ball centre [rad] (the ball's logo,
  /// measured once). A blob cut by the search disc's edge (the brand near the limb) is located
  /// by fitting its uncut rim to a circle of this size on the sphere, not by its area-weighted
  /// normal (which the cut pulls toward the ball centre); 0: no rim fit (cut blobs keep the
  /// area-weighted centre).
  double brand_angular_radius = 0.35;
  double min_rim_arc = 1.6;       ///< a cut blob's rim must span this much of the circle [rad]
  double max_rim_rms = 0.06;      ///< the rim's RMS distance from the fitted circle [rad]
  /// "" when usable, else a sentence naming the bad field.
  std::string validate() const;
};

/// One frame's result.
struct BrandDetection {
  bool found = false;
  double u = 0.0, v = 0.0;   ///< brand centre in the full image [px]
  double confidence = 0.0;   ///< sqrt(1 - (d/R)^2), d the distance to the ball centre [0..1]
  double area = 0.0;         ///< blob area in the normalised crop [px^2]
  bool rim_fit = false;      ///< the blob was cut by the limb: centre from the rim fit
  std::string reason;        ///< why nothing was found ("" when found)
};

/// Stateful per camera: the background adapts frame by frame (001 eq 6). Call reset() when
/// the ball's track restarts (new flight, lost ball).
class BrandRecognizer {
 public:
  explicit BrandRecognizer(const BrandRecognitionConfig& config = {});
  /// Recognises the brand on the ball `ball` in the 8-bit grey `image`.
  BrandDetection process(const cv::Mat& image, const BallImage& ball);
  void reset();
  const BrandRecognitionConfig& config() const { return config_; }

 private:
  BrandRecognitionConfig config_;
  cv::Mat background_;  // I_bk, CV_32F, crop_size x crop_size
};

}  // namespace vision
}  // namespace topspin
