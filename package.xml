<?xml version="1.0"?>
<package format="2">
  <name>topspin</name>
  <version>0.6.0</version>
  <description>
    See the ping-pong ball, know its spin, predict where and when it bounces and arrives:
    flight and rebound models, estimators (polynomial, Nelder-Mead, Ceres, EKF), a simulated
    scene, and ROS 1 nodelets for a table-tennis robot.
  </description>
  <maintainer email="maintainers@users.noreply.topspin.example">topspin developers</maintainer>
  <license>BSD-3-Clause</license>
  <author>topspin developers</author>

  <buildtool_depend>catkin</buildtool_depend>

  <!-- ROS packages (build, export and run) -->
  <depend>roscpp</depend>
  <depend>nodelet</depend>
  <depend>pluginlib</depend>
  <depend>std_msgs</depend>
  <depend>geometry_msgs</depend>
  <depend>sensor_msgs</depend>
  <depend>visualization_msgs</depend>
  <depend>tf2</depend>
  <depend>tf2_ros</depend>
  <depend>tf2_eigen</depend>
  <depend>tf2_geometry_msgs</depend>
  <depend>rosbag</depend>
  <depend>dynamic_reconfigure</depend>
  <depend>diagnostic_updater</depend>
  <depend>message_filters</depend>
  <depend>cv_bridge</depend>
  <depend>image_transport</depend>
  <build_depend>message_generation</build_depend>
  <build_export_depend>message_runtime</build_export_depend>
  <exec_depend>message_runtime</exec_depend>

  <!-- System libraries by rosdep key: the installed headers include Eigen, OpenCV, Ceres and
       yaml-cpp; ViSP is linked by topspin_core. -->
  <depend>eigen</depend>
  <depend>libopencv-dev</depend>
  <depend>libceres-dev</depend>
  <depend>visp</depend>
  <depend>yaml-cpp</depend>
  <!-- topspin_bench (the benches and accuracy harnesses) -->
  <build_depend>benchmark</build_depend>
  <exec_depend>benchmark</exec_depend>

  <!-- Run time: the launch files (nodelet manager, rviz:=true), scripts/realtime (chrt) and
       the audit's plot script (scripts/audit_plots.py) -->
  <exec_depend>roslaunch</exec_depend>
  <exec_depend>rviz</exec_depend>
  <exec_depend>util-linux</exec_depend>
  <exec_depend>python3-matplotlib</exec_depend>
  <exec_depend>python3-numpy</exec_depend>

  <!-- Tests: gtests, rostests (rospy test nodes), the headless rviz screenshot -->
  <test_depend>gtest</test_depend>
  <test_depend>rostest</test_depend>
  <test_depend>rosunit</test_depend>
  <test_depend>rospy</test_depend>
  <test_depend>rostopic</test_depend>
  <test_depend>rosservice</test_depend>
  <test_depend>rosnode</test_depend>
  <test_depend>rosgraph_msgs</test_depend>
  <test_depend>diagnostic_msgs</test_depend>
  <test_depend>xvfb</test_depend>
  <test_depend>imagemagick</test_depend>

  <export>
    <nodelet plugin="${prefix}/nodelet_plugins.xml"/>
  </export>
</package>
