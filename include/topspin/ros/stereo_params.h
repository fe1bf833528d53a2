/// @file Parameters of topspin/StereoTriangulation (config/stereo_triangulation.yaml) and the
/// sensor_msgs/CameraInfo <-> vision::CameraInfo converter.
#pragma once

#include <sensor_msgs/CameraInfo.h>

#include <string>

#include "topspin/ros/param_set.h"
#include "topspin/vision/camera.h"
#include "topspin/vision/stereo_pipeline.h"

namespace topspin {
namespace bridge {

/// topspin/StereoTriangulation (config/stereo_triangulation.yaml).
struct StereoParams {
  std::string cameras_file = "";   ///< config/cameras.yaml: position cameras (calibration, frames)
  std::string frame = "table";     ///< frame of the published observations
  bool approximate_sync = false;   ///< ApproximateTime instead of ExactTime image sync
  int queue_size = 10;             ///< synchroniser queue [-]
  double max_interval = 0.002;     ///< approximate sync: largest stamp difference [s]
  /// The pipeline: vision::PipelineParams itself, read straight into (pixel_sigma,
  /// triangulation.max_reprojection_px, detector.roi_half_size, use_roi; the rest at the core's
  /// values), its defaults the core's; the nodelet sets defer_background itself.
  vision::PipelineParams pipeline;
  double camera_timeout = 0.5;     ///< warn when a camera or the sync is silent this long [s]
  io::StampGateConfig stamps;         ///< stamp gate of the live inputs (io::StampGate)
};
void declare(StereoParams* p, ParamSet* set);

/// Converts and validates a CameraInfo message; "" or a sentence naming the bad field.
std::string fromMsg(const sensor_msgs::CameraInfo& m, vision::CameraInfo* out);
sensor_msgs::CameraInfo toMsg(const vision::CameraInfo& c, const std::string& frame_id);

}  // namespace bridge
}  // namespace topspin
