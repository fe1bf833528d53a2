/// @file Static camera frames from a calibration YAML (config/cameras.yaml) as tf2 transforms.
#pragma once

#include <string>
#include <vector>

#include <geometry_msgs/TransformStamped.h>

namespace topspin {
namespace bridge {

/// Parses the `cameras:` list of `text` (`source` names it in errors). Returns "" or a sentence
/// naming the entry and field; the quaternion must have unit norm (within 1e-3).
std::string parseCameraFrames(const std::string& text, const std::string& source,
                              std::vector<geometry_msgs::TransformStamped>* out);
/// Same, from a file.
std::string loadCameraFrames(const std::string& path,
                             std::vector<geometry_msgs::TransformStamped>* out);

}  // namespace bridge
}  // namespace topspin
