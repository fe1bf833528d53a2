/// @file Parameters of topspin/SpinEstimation (config/spin_estimation.yaml): the member
/// initialisers are the defaults (the one place they live), declare() binds them with ranges.
#pragma once

#include <string>

#include "topspin/ros/param_set.h"
#include "topspin/vision/brand_pipeline.h"
#include "topspin/vision/brand_spin.h"

namespace topspin {
namespace bridge {

struct SpinEstimationParams {
  std::string cameras = "pantilt_left,pantilt_right";  ///< pan-tilt camera namespaces, comma-separated
  std::string frame = "table";        ///< frame of the ball state and of the published spin
  double frame_tolerance = 0.002;     ///< images this close in time are one frame [s]
  double state_timeout = 0.1;         ///< a ball state older than this is not used [s]
  double prior_timeout = 0.5;         ///< a trajectory spin older than this is not used [s]
  /// The brand steps and the spin fit: vision::BrandPipelineConfig and BrandSpinConfig
  /// themselves, read straight into, their defaults the core's: ball_radius, and of the
  /// recognition threshold, relative_threshold, alpha, min_confidence, brand_angular_radius;
  /// min_frames and max_rate of the fit (the rest at the core's values). The fit also drops
  /// samples below the recognition's min_confidence (brandSpinConfig()).
  vision::BrandPipelineConfig pipeline;
  vision::BrandSpinConfig spin;
  /// Take the trajectory prior from the ball state's spin (a filter with spin as state) as
  /// well as from `spin_prior`.
  bool prior_from_state = false;
  /// The lab's table (preset or YAML, contracts.md section 12): its surface height tells when
  /// the ball bounced between its state and an image (the brand track restarts there).
  std::string setup = "ittf";
  /// Images per camera held for their camera's tf (tf2_ros::MessageFilter queue); the oldest is
  /// dropped, seen without a brand, when more wait [-]
  int tf_queue = 3;
  io::StampGateConfig stamps;         ///< stamp gate of the live inputs (io::StampGate)
};
void declare(SpinEstimationParams* p, ParamSet* set);
/// The spin fit's configuration: p.spin with min_confidence at most the recognition's.
vision::BrandSpinConfig brandSpinConfig(const SpinEstimationParams& p);

}  // namespace bridge
}  // namespace topspin
