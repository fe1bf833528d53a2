/// @file The pan-tilt heads' description, read in one place by BallSimulator's simulated heads
/// (src/ros/pan_tilt_heads.cpp), every topspin/PanTiltTracker and the tracking rostest: from one
/// parameter namespace (`pantilt`, loaded from config/pan_tilt_heads.yaml; a real robot loads
/// its own heads' YAML there) the head names (`heads`), the limits shared by all heads (joint,
/// velocity, acceleration, latency: declareLimits, the one declaration of those keys), and per
/// head `<name>/base_x`, `base_y`, `base_z` [m], `base_yaw` [rad] (default 001's layout,
/// pantilt::defaultPanTiltLayout()) and `<name>/<limit key>` overrides. Validated: ranges, inverted
/// limits, non-finite bases, a base inside the table volume, duplicate names.
#pragma once

#include <string>
#include <vector>

#include <ros/node_handle.h>
#include <yaml-cpp/yaml.h>

#include "topspin/ros/param_set.h"
#include "topspin/pantilt/pan_tilt.h"
#include "topspin/pantilt/pan_tilt_layout.h"

namespace topspin {
namespace bridge {

/// One head as the description gives it.
struct PanTiltHeadConfig {
  pantilt::PanTiltBase base;      ///< name and base pose (table frame)
  pantilt::PanTiltLimits limits;  ///< joint, velocity, acceleration limits and latency
};

/// The one declaration of the head limit keys (pan_min, pan_max, tilt_min, tilt_max,
/// velocity_max, acceleration_max, latency); defaults are pantilt::PanTiltLimits'.
void declareLimits(pantilt::PanTiltLimits* l, ParamSet* set);
/// A head's base keys: base_x, base_y, base_z [m], base_yaw [rad].
void declareBase(pantilt::PanTiltBase* b, ParamSet* set);
/// The default `heads` value: the names of pantilt::defaultPanTiltLayout(), comma-separated.
std::string defaultHeadNames();
/// Splits a comma-separated list of head names (empty entries dropped).
std::vector<std::string> splitHeadNames(const std::string& heads);

/// Reads the description under `ns` (see the file comment) into *out; returns "" or one
/// sentence naming the parameter or head.
std::string readHeadConfigs(const ros::NodeHandle& ns, std::vector<PanTiltHeadConfig>* out);
/// The same rules from the YAML file's map (config/pan_tilt_heads.yaml); keys that are not the
/// description's are left to their readers.
std::string readHeadConfigs(const YAML::Node& node, std::vector<PanTiltHeadConfig>* out);
/// The entry named `head` of `heads`, or nullptr.
const PanTiltHeadConfig* findHead(const std::vector<PanTiltHeadConfig>& heads, const std::string& head);

}  // namespace bridge
}  // namespace topspin
