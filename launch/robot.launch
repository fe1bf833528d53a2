<?xml version="1.0"?>
<!-- The robot: one nodelet manager, the prediction and rebound nodelets on real inputs, optional
     rviz. The whole pipeline, as scripts/demo runs it on simulated cameras:
       roslaunch topspin robot.launch stereo:=true pantilt:=true
     stereo:=true: topspin/StereoTriangulation on the two position cameras of `cameras`
       (their images in left_camera/ and right_camera/: image_raw + camera_info) publishes the
       BallObservations on `observation_topic`, and camera_frames broadcasts their static frames
       from the same file. Without it the observations come from elsewhere on `observation_topic`.
     pantilt:=true: the two pan-tilt heads (001): their trackers and brand-mode SpinEstimation
       (launch/pantilt.launch; each head's joint_states, command, image_raw and camera_info in
       left_head/ and right_head/, its tf chain from the heads' driver); the EKF then takes the
       brand spin on `spin_topic` as input. Without it a spin on `spin_topic` is taken as input
       only with spin_as_state:=false.
     Relative topic names resolve in namespace topspin. respawn:=true restarts a crashed manager
     or nodelet. Across machines (camera PC / control PC, as in 002) set ROS_MASTER_URI and
     ROS_IP as usual, declare the machines in a launch file passed as machines:=FILE and pick the
     one that runs the pipeline with machine:=NAME. -->
<launch>
  <arg name="respawn" default="true"/>
  <arg name="model" default="topspin"/>
  <!-- The lab's table and net: ittf | no_net | FILE.yaml (docs/design/contracts.md section 12). -->
  <arg name="setup" default="ittf"/>
  <arg name="observation_topic" default="/topspin/observation"/>
  <arg name="spin_topic" default="/topspin/spin"/>
  <arg name="stereo" default="false"/>
  <arg name="left_camera" default="stereo_left"/>
  <arg name="right_camera" default="stereo_right"/>
  <arg name="camera_frames" default="$(arg stereo)"/>
  <arg name="approximate_sync" default="false"/>
  <arg name="pantilt" default="false"/>
  <arg name="left_head" default="pantilt_left"/>
  <arg name="right_head" default="pantilt_right"/>
  <arg name="heads_config" default="$(find topspin)/config/pan_tilt_heads.yaml"/>
  <arg name="rate_hz" default="120"/>
  <arg name="spin_as_state" default="$(eval not pantilt)"/>
  <arg name="cameras" default="$(find topspin)/config/cameras.yaml"/>
  <arg name="realtime_priority" default="20"/>
  <arg name="rviz" default="false"/>
  <arg name="machines" default=""/>
  <arg name="machine" default=""/>

  <include if="$(eval machines != '')" file="$(arg machines)"/>

  <include file="$(find topspin)/launch/pipeline.launch">
    <arg name="respawn" value="$(arg respawn)"/>
    <arg name="model" value="$(arg model)"/>
    <arg name="setup" value="$(arg setup)"/>
    <arg name="observation_topic" value="$(arg observation_topic)"/>
    <arg name="spin_topic" value="$(arg spin_topic)"/>
    <arg name="spin_as_state" value="$(arg spin_as_state)"/>
    <arg name="realtime_priority" value="$(arg realtime_priority)"/>
    <arg name="machine" value="$(arg machine)"/>
  </include>

  <include if="$(arg stereo)" file="$(find topspin)/launch/stereo.launch">
    <arg name="start_manager" value="false"/>
    <arg name="respawn" value="$(arg respawn)"/>
    <arg name="cameras_file" value="$(arg cameras)"/>
    <arg name="approximate_sync" value="$(arg approximate_sync)"/>
    <arg name="left_camera" value="$(arg left_camera)"/>
    <arg name="right_camera" value="$(arg right_camera)"/>
    <arg name="observation_topic" value="$(arg observation_topic)"/>
    <arg name="camera_frames" value="$(arg camera_frames)"/>
    <arg name="machine" value="$(arg machine)"/>
  </include>

  <include if="$(arg pantilt)" file="$(find topspin)/launch/pantilt.launch">
    <arg name="respawn" value="$(arg respawn)"/>
    <arg name="model" value="$(arg model)"/>
    <arg name="setup" value="$(arg setup)"/>
    <arg name="observation_topic" value="$(arg observation_topic)"/>
    <arg name="spin_topic" value="$(arg spin_topic)"/>
    <arg name="left_head" value="$(arg left_head)"/>
    <arg name="right_head" value="$(arg right_head)"/>
    <arg name="heads_config" value="$(arg heads_config)"/>
    <arg name="rate_hz" value="$(arg rate_hz)"/>
    <arg name="machine" value="$(arg machine)"/>
  </include>

  <node if="$(arg rviz)" pkg="rviz" type="rviz" name="rviz"
        args="-d $(find topspin)/rviz/topspin.rviz"/>
</launch>
