<?xml version="1.0"?>
<!-- Brand-mode spin with two pan-tilt heads (001), in an existing nodelet manager, namespace
     `topspin`: one topspin/PanTiltTracker per head (joint states, long-lens image, prediction
     -> joint velocity commands), topspin/SpinEstimation on the two long-lens cameras (-> `spin`,
     METHOD_BRAND, or the trajectory spin when the brand cannot be read), and a second
     TrajectoryPrediction (`trajectory_spin`, spin as state, its outputs under trajectory_spin/)
     whose state carries the trajectory spin that SpinEstimation takes as its prior (it picks the
     brand's alias above 377 rad/s). The main TrajectoryPrediction then takes `spin` as its input
     (spin_as_state:=false in the including file). Included by demo.launch (brand:=true) and
     robot.launch (pantilt:=true). -->
<launch>
  <arg name="manager" default="topspin_manager"/>
  <arg name="respawn" default="false"/>
  <arg name="model" default="topspin"/>
  <!-- The lab's table and net: ittf | no_net | FILE.yaml (docs/design/contracts.md section 12). -->
  <arg name="setup" default="ittf"/>
  <arg name="observation_topic" default="observation"/>
  <arg name="rate_hz" default="120"/>
  <arg name="machine" default=""/>
  <!-- The heads' description (names, base poses, limits): read by the trackers here and by
       BallSimulator's simulated heads; a robot with real heads passes its own file. -->
  <arg name="heads_config" default="$(find topspin)/config/pan_tilt_heads.yaml"/>

  <group ns="topspin">
    <rosparam command="load" ns="pantilt" file="$(arg heads_config)"/>
    <node pkg="nodelet" type="nodelet" name="pantilt_left_tracker"
          args="load topspin/PanTiltTracker $(arg manager)" output="screen"
          respawn="$(arg respawn)" machine="$(arg machine)">
      <rosparam command="load" file="$(find topspin)/config/pan_tilt_tracker.yaml"/>
      <param name="head" value="pantilt_left"/>
      <param name="model" value="$(arg model)"/>
      <param name="setup" value="$(arg setup)"/>
      <param name="rate_hz" value="$(arg rate_hz)"/>
    </node>
    <node pkg="nodelet" type="nodelet" name="pantilt_right_tracker"
          args="load topspin/PanTiltTracker $(arg manager)" output="screen"
          respawn="$(arg respawn)" machine="$(arg machine)">
      <rosparam command="load" file="$(find topspin)/config/pan_tilt_tracker.yaml"/>
      <param name="head" value="pantilt_right"/>
      <param name="model" value="$(arg model)"/>
      <param name="setup" value="$(arg setup)"/>
      <param name="rate_hz" value="$(arg rate_hz)"/>
    </node>

    <node pkg="nodelet" type="nodelet" name="spin_estimation"
          args="load topspin/SpinEstimation $(arg manager)" output="screen"
          respawn="$(arg respawn)" machine="$(arg machine)">
      <rosparam command="load" file="$(find topspin)/config/spin_estimation.yaml"/>
      <param name="prior_from_state" value="true"/>
      <param name="setup" value="$(arg setup)"/>
      <remap from="state" to="trajectory_spin/state"/>
    </node>

    <node pkg="nodelet" type="nodelet" name="trajectory_spin"
          args="load topspin/TrajectoryPrediction $(arg manager)" output="screen"
          respawn="$(arg respawn)" machine="$(arg machine)">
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
