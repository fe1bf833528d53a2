// Standalone node of topspin/PanTiltTracker: a nodelet::Loader of the nodelet, so node and
// nodelet cannot drift apart (remappings and private parameters are passed through).
#include <nodelet/loader.h>
#include <ros/ros.h>

int main(int argc, char** argv) {
  ros::init(argc, argv, "pan_tilt_tracker");
  nodelet::Loader loader;
  nodelet::M_string remap(ros::names::getRemappings());
  nodelet::V_string nargv;
  if (!loader.load(ros::this_node::getName(), "topspin/PanTiltTracker", remap, nargv)) {
    ROS_FATAL("pan_tilt_tracker: cannot load the topspin/PanTiltTracker nodelet");
    return 1;
  }
  ros::spin();
  return 0;
}
