#include "topspin/ros/camera_frames.h"

#include <cmath>
#include <fstream>
#include <sstream>

#include <yaml-cpp/yaml.h>

namespace topspin {
namespace bridge {

std::string parseCameraFrames(const std::string& text, const std::string& source,
                              std::vector<geometry_msgs::TransformStamped>* out) {
  std::vector<geometry_msgs::TransformStamped> frames;
  try {
    const YAML::Node root = YAML::Load(text);
    const YAML::Node list = root["cameras"];
    if (!list || !list.IsSequence()) return source + ": no `cameras:` list";
    for (size_t i = 0; i < list.size(); ++i) {
      const YAML::Node c = list[i];
      const std::string where = source + ": cameras[" + std::to_string(i) + "]";
      if (!c["frame"] || !c["parent"] || !c["translation"] || !c["rotation"])
        return where + " needs frame, parent, translation and rotation";
      const auto t = c["translation"].as<std::vector<double>>();
      const auto q = c["rotation"].as<std::vector<double>>();
      if (t.size() != 3) return where + ".translation must have 3 numbers [m]";
      if (q.size() != 4) return where + ".rotation must be a quaternion [x, y, z, w]";
      const double n = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
      if (!std::isfinite(n) || std::abs(n - 1.0) > 1e-3)
        return where + ".rotation is not a unit quaternion";
      for (double v : t)
        if (!std::isfinite(v)) return where + ".translation is not finite";
      geometry_msgs::TransformStamped tf;
      tf.header.frame_id = c["parent"].as<std::string>();
      tf.child_frame_id = c["frame"].as<std::string>();
      if (tf.header.frame_id.empty() || tf.child_frame_id.empty() ||
          tf.header.frame_id == tf.child_frame_id)
        return where + ": frame and parent must be two different non-empty names";
      tf.transform.translation.x = t[0];
      tf.transform.translation.y = t[1];
      tf.transform.translation.z = t[2];
      tf.transform.rotation.x = q[0] / n;
      tf.transform.rotation.y = q[1] / n;
      tf.transform.rotation.z = q[2] / n;
      tf.transform.rotation.w = q[3] / n;
      frames.push_back(tf);
    }
  } catch (const YAML::Exception& e) {
    return source + ": " + e.what();
  }
  *out = frames;
  return "";
}

std::string loadCameraFrames(const std::string& path,
                             std::vector<geometry_msgs::TransformStamped>* out) {
  std::ifstream in(path);
  if (!in) return path + ": cannot be opened";
  std::stringstream ss;
  ss << in.rdbuf();
  return parseCameraFrames(ss.str(), path, out);
}

}  // namespace bridge
}  // namespace topspin
