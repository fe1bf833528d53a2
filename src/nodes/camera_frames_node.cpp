// topspin camera_frames: broadcasts the static camera frames of a calibration YAML
// (~cameras_file, config/cameras.yaml: table -> each camera's frame) on /tf_static, as
// BallSimulator does for the simulated rig. robot.launch stereo:=true runs it so that the
// stereo triangulation and rviz find the real cameras' frames from the same file the
// triangulation reads. A bad file: one FATAL line naming the entry and field, exit 1.
#include <string>
#include <vector>

#include <ros/ros.h>
#include <tf2_ros/static_transform_broadcaster.h>

#include "topspin/ros/camera_frames.h"

int main(int argc, char** argv) {
  ros::init(argc, argv, "camera_frames");
  ros::NodeHandle pnh("~");
  std::string path;
  if (!pnh.getParam("cameras_file", path) || path.empty()) {
    ROS_FATAL("camera_frames: parameter ~cameras_file: required (config/cameras.yaml)");
    return 1;
  }
  std::vector<geometry_msgs::TransformStamped> frames;
  const std::string error = topspin::bridge::loadCameraFrames(path, &frames);
  if (!error.empty()) {
    ROS_FATAL("camera_frames: parameter ~cameras_file: %s", error.c_str());
    return 1;
  }
  if (frames.empty()) {
    ROS_FATAL("camera_frames: parameter ~cameras_file: %s has no camera", path.c_str());
    return 1;
  }
  const ros::Time now = ros::Time::now();
  for (auto& f : frames) f.header.stamp = now;
  tf2_ros::StaticTransformBroadcaster broadcaster;
  broadcaster.sendTransform(frames);
  ROS_INFO("camera_frames: %zu static frames from %s", frames.size(), path.c_str());
  ros::spin();
  return 0;
}
