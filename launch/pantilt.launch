<?xml version="1.0"?>
<!-- Brand-mode spin with two pan-tilt heads (001), in an existing nodelet manager, namespace
     `topspin`: one topspin/PanTiltTracker per head (joint states, long-lens image, prediction
     -> joint velocity commands), topspin/SpinEstimation on the two long-lens cameras (-> `spin`,
     METHOD_BRAND, or the trajectory spin when the brand cannot be read), and a second
     TrajectoryPrediction (`trajectory_spin`, spin as state, its outputs under trajectory_spin/)
     whose state carries the trajectory spin that SpinEstimation takes as its prior (it picks the
     brand's alias above 377 rad/s). The main TrajectoryPrediction then takes `spin` as its input
     (spin_as_state:=false in the including file). Included by demo.launch (brand:=true) and
     robot.launch (pantilt:=true). left_head / right_head: where the topics of the heads named
     pantilt_left and pantilt_right (config/pan_tilt_heads.yaml) really are (a namespace holding
     joint_states, command, image_raw, camera_info; relative names resolve in topspin). The heads'
     tf chain (<head>_base .. <head>_optical at the joint angles) comes from the heads' driver
     (in the demo: BallSimulator's simulated heads). -->
<launch>
  <arg name="manager" default="topspin_manager"/>
  <arg name="respawn" default="false"/>
  <arg name="model" default="topspin"/>
  <!-- The lab's table and net: ittf | no_net | FILE.yaml (docs/design/contracts.md section 12). -->
  <arg name="setup" default="ittf"/>
  <arg name="observation_topic" default="observation"/>
  <!-- SpinEstimation's output (the main TrajectoryPrediction's spin input) -->
  <arg name="spin_topic" default="spin"/>
  <arg name="rate_hz" default="120"/>
  <arg name="left_head" default="pantilt_left"/>
  <arg name="right_head" default="pantilt_right"/>
  <arg name="machine" default=""/>
  <!-- What drives the trackers (the ball's start state): the main filter's prediction and state
       (default), or trajectory_spin/prediction and trajectory_spin/state, the filter loaded here,
       next to the heads (the two-machine camera PC: the heads do not wait on the link). -->
  <arg name="tracker_prediction_topic" default="prediction"/>
  <arg name="tracker_state_topic" default="state"/>
  <!-- The heads' description (names, base poses, limits): read by the trackers here and by
       BallSimulator's simulated heads; a robot with real heads passes its own file. -->
  <arg name="heads_config" default="$(find topspin)/config/pan_tilt_heads.yaml"/>

  <group ns="topspin">
    <rosparam command="load" ns="pantilt" file="$(arg heads_config)"/>
    <node pkg="nodelet" type="nodelet" name="pantilt_left_tracker"
          args="load topspin/PanTiltTracker $(arg manager)" output="screen"
          respawn="$(arg respawn)" machine="$(arg machine)"
          launch-prefix="$(find topspin)/scripts/loader_guard">
      <rosparam command="load" file="$(find topspin)/config/pan_tilt_tracker.yaml"/>
      <param name="head" value="pantilt_left"/>
      <remap from="pantilt_left/joint_states" to="$(arg left_head)/joint_states"/>
      <remap from="pantilt_left/command" to="$(arg left_head)/command"/>
      <remap from="pantilt_left/image_raw" to="$(arg left_head)/image_raw"/>
      <remap from="pantilt_left/camera_info" to="$(arg left_head)/camera_info"/>
      <remap from="prediction" to="$(arg tracker_prediction_topic)"/>
      <remap from="state" to="$(arg tracker_state_topic)"/>
      <param name="model" value="$(arg model)"/>
      <param name="setup" value="$(arg setup)"/>
      <param name="rate_hz" value="$(arg rate_hz)"/>
    </node>
    <node pkg="nodelet" type="nodelet" name="pantilt_right_tracker"
          args="load topspin/PanTiltTracker $(arg manager)" output="screen"
          respawn="$(arg respawn)" machine="$(arg machine)"
          launch-prefix="$(find topspin)/scripts/loader_guard">
      <rosparam command="load" file="$(find topspin)/config/pan_tilt_tracker.yaml"/>
      <param name="head" value="pantilt_right"/>
      <remap from="pantilt_right/joint_states" to="$(arg right_head)/joint_states"/>
      <remap from="pantilt_right/command" to="$(arg right_head)/command"/>
      <remap from="pantilt_right/image_raw" to="$(arg right_head)/image_raw"/>
      <remap from="pantilt_right/camera_info" to="$(arg right_head)/camera_info"/>
      <remap from="prediction" to="$(arg tracker_prediction_topic)"/>
      <remap from="state" to="$(arg tracker_state_topic)"/>
      <param name="model" value="$(arg model)"/>
      <param name="setup" value="$(arg setup)"/>
      <param name="rate_hz" value="$(arg rate_hz)"/>
    </node>

    <node pkg="nodelet" type="nodelet" name="spin_estimation"
          args="load topspin/SpinEstimation $(arg manager)" output="screen"
          respawn="$(arg respawn)" machine="$(arg machine)"
          launch-prefix="$(find topspin)/scripts/loader_guard">
      <rosparam command="load" file="$(find topspin)/config/spin_estimation.yaml"/>
      <param name="prior_from_state" value="true"/>
      <remap from="pantilt_left/image_raw" to="$(arg left_head)/image_raw"/>
      <remap from="pantilt_left/camera_info" to="$(arg left_head)/camera_info"/>
      <remap from="pantilt_right/image_raw" to="$(arg right_head)/image_raw"/>
      <remap from="pantilt_right/camera_info" to="$(arg right_head)/camera_info"/>
      <param name="setup" value="$(arg setup)"/>
      <remap from="state" to="trajectory_spin/state"/>
      <remap from="spin" to="$(arg spin_topic)"/>
    </node>

    <node pkg="nodelet" type="nodelet" name="trajectory_spin"
          args="load topspin/TrajectoryPrediction $(arg manager)" output="screen"
          respawn="$(arg respawn)" machine="$(arg machine)"
          launch-prefix="$(find topspin)/scripts/loader_guard">
      <rosparam command="load" file="$(find topspin)/config/prediction.yaml"/>
      <param name="model" value="$(arg model)"/>
      <param name="setup" value="$(arg setup)"/>
      <param name="spin_as_state" value="true"/>
      <remap from="observation" to="$(arg observation_topic)"/>
      <remap from="spin" to="trajectory_spin/spin"/>
      <remap from="state" to="trajectory_spin/state"/>
      <remap from="prediction" to="trajectory_spin/prediction"/>
      <remap from="markers" to="trajectory_spin/markers"/>
      <remap from="markers/table" to="trajectory_spin/markers/table"/>
      <remap from="predict_trajectory" to="trajectory_spin/predict_trajectory"/>
    </node>
  </group>
</launch>
