/// @file The position-vision pipeline of one synchronised set of N >= 2 images: image checks,
/// per-camera detection (region of interest from the predicted position, full-frame
/// fallback), triangulation with gating, and the observation. The StereoTriangulation
/// nodelet is a thin wrapper around this class.
#pragma once

#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <string>
#include <utility>
#include <vector>

#include "topspin/vision/camera.h"
#include "topspin/vision/detector.h"
#include "topspin/vision/triangulation.h"

namespace topspin {
namespace vision {

struct PipelineParams {
  DetectorParams detector;
  TriangulationOptions triangulation;
  double pixel_sigma = 0.3;        ///< detection noise per axis, for the covariance [px]
  double max_track_gap_s = 0.05;   ///< predict a region of interest only this long [s]
  bool use_roi = true;
  /// Leave the background update (every DetectorParams::background_every frames, about 1 ms
  /// per camera) to updateBackgrounds(), called after the observation is published.
  bool defer_background = false;
};

/// "" when fine, else a sentence naming the bad field.
std::string validate(const PipelineParams& p);

/// A triangulated ball position.
struct Observation {
  double stamp = 0.0;                                   ///< exposure time [s]
  Eigen::Vector3d position = Eigen::Vector3d::Zero();   ///< ball centre in `table` [m]
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero(); ///< [m^2]
  std::vector<Eigen::Vector2d> pixels;  ///< detected centre per camera (NaN where unused) [px]
  std::vector<int> cameras;             ///< indices of the cameras used
  double rms_reprojection_px = 0.0;
};

enum class FrameStatus {
  kObservation,   ///< an observation was produced
  kNoBall,        ///< no ball in enough views
  kAmbiguous,     ///< more than one ball candidate where it matters
  kBadImage,      ///< wrong size, encoding, empty
  kLearning,      ///< the background model is being initialised
  kGated,         ///< triangulation rejected (reprojection error, geometry)
  kOutOfOrder,    ///< stamp not after the previous one
};
const char* toString(FrameStatus s);

struct FrameResult {
  FrameStatus status = FrameStatus::kNoBall;
  std::string message;          ///< one line naming the problem, "" for an observation
  Observation observation;      ///< valid when status == kObservation
  std::vector<DetectResult> detections;  ///< per camera
  int roi_hits = 0;             ///< cameras whose answer came from the region of interest
  int full_frame_searches = 0;  ///< cameras that searched the whole image [-]
  double detect_s = 0.0;        ///< wall time of the detection in every camera [s]
  double triangulate_s = 0.0;   ///< wall time of the triangulation [s]
};

class StereoPipeline {
 public:
  StereoPipeline(std::vector<Camera> cameras, PipelineParams params = {});
  const std::vector<Camera>& cameras() const { return cameras_; }
  const PipelineParams& params() const { return params_; }
  /// Replaces camera `index`'s pose in `table` (from tf2).
  void setCameraPose(std::size_t index, const Eigen::Isometry3d& T_table_cam);
  /// Replaces camera `index` (e.g. a new CameraInfo); a new image size resets its background.
  void setCamera(std::size_t index, const Camera& camera);
  /// Sets camera `index`'s background model from an image of the empty scene.
  void setBackground(std::size_t index, const cv::Mat& bgr);

  /// Processes one synchronised set (images[i] from cameras()[i]; encodings "bgr8"/"rgb8").
  /// Never throws on bad input: the status and message say what was wrong.
  FrameResult process(double stamp, const std::vector<cv::Mat>& images,
                      const std::vector<std::string>& encodings);
  /// Forgets the track (the region of interest); keeps the background models.
  void resetTrack();
  /// With PipelineParams::defer_background: the background update of the last process()
  /// call. Call it after process() while its images are still alive (it reads them; it does
  /// not copy them); a later process() drops an update not applied. No-op otherwise.
  void updateBackgrounds();

 private:
  bool predict(double stamp, Eigen::Vector3d* p) const;
  std::vector<Camera> cameras_;
  PipelineParams params_;
  std::vector<BallDetector> detectors_;
  std::vector<Observation> track_;  ///< the last two observations
  /// Deferred background updates: per camera, the image (a header, not a copy) and its result.
  std::vector<std::pair<cv::Mat, DetectResult>> pending_;
  double last_stamp_ = -1e300;
};

}  // namespace vision
}  // namespace topspin
