<?xml version="1.0"?>
<!-- The camera PC of a two-machine run (scripts/two_machines, issue 19; docs/design/two_machines.md):
     its own nodelet manager (camera_manager, respawned when it dies) holding the camera side of
     the default demo, from the demo's own launch files: BallSimulator (simulator.launch: the
     cameras and the two pan-tilt heads), StereoTriangulation (stereo.launch), the two
     PanTiltTrackers, SpinEstimation (brand) and its trajectory_spin filter (pantilt.launch; the
     trackers follow the control PC's prediction, as on one machine, or with
     tracker_filter:=trajectory_spin the filter on this PC), all publishing on
     camera/observation and camera/spin; and the link relay (scripts/link_relay)
     that holds link_delay_s, drops link_loss and shifts the stamps by clock_offset_s (the camera
     PC's clock) before observations and spins cross to the control PC as /topspin/observation
     and /topspin/spin. brand:=false render_images:=true: stereo images, no heads (the demo's
     images mode); brand:=false render_images:=false: positions only (the demo's fast mode). Started
     with ROS_IP set to the camera PC's address and ROS_MASTER_URI at the control PC's master. -->
<launch>
  <arg name="shots" default="8"/>
  <arg name="seed" default="1"/>
  <!-- the whole system (default), as the default demo -->
  <arg name="brand" default="true"/>
  <arg name="render_images" default="$(arg brand)"/>
  <arg name="rate_hz" default="$(eval 120 if brand else 150)"/>
  <arg name="link_delay_s" default="0.0"/>
  <arg name="link_loss" default="0.0"/>
  <arg name="link_seed" default="1"/>
  <arg name="clock_offset_s" default="0.0"/>
  <arg name="relay_stats" default=""/>
  <arg name="respawn" default="true"/>
  <arg name="realtime_priority" default="20"/>
  <!-- what steers the heads: main (default: the control PC's prediction and state, across the
       link and back, as on one machine) or trajectory_spin (the filter on this PC: the heads do
       not wait on the link, but it tracks worse, docs/results/two_machines.md) -->
  <arg name="tracker_filter" default="main"/>

  <param if="$(arg render_images)" name="/use_sim_time" value="true"/>

  <group ns="topspin">
    <!-- SCHED_RR like the control PC's manager (scripts/realtime; 0 = normal scheduling) -->
    <node pkg="nodelet" type="nodelet" name="camera_manager" args="manager" output="screen"
          respawn="$(arg respawn)"
          launch-prefix="$(find topspin)/scripts/realtime $(arg realtime_priority)">
      <param name="num_worker_threads" value="4"/>
    </node>
  </group>

  <!-- the control PC starts the shots once its side is connected (a latched sim/start) -->
  <include file="$(find topspin)/launch/simulator.launch">
    <arg name="manager" value="camera_manager"/>
    <arg name="shots" value="$(arg shots)"/>
    <arg name="seed" value="$(arg seed)"/>
    <arg name="brand" value="$(arg brand)"/>
    <arg name="render_images" value="$(arg render_images)"/>
    <arg name="rate_hz" value="$(arg rate_hz)"/>
    <arg name="wait_for_start" value="true"/>
    <arg name="observation_topic" value="camera/observation"/>
    <arg name="respawn" value="$(arg respawn)"/>
  </include>

  <include if="$(arg render_images)" file="$(find topspin)/launch/stereo.launch">
    <arg name="manager" value="camera_manager"/>
    <arg name="start_manager" value="false"/>
    <arg name="respawn" value="$(arg respawn)"/>
    <arg name="observation_topic" value="camera/observation"/>
  </include>

  <include if="$(arg brand)" file="$(find topspin)/launch/pantilt.launch">
    <arg name="manager" value="camera_manager"/>
    <arg name="respawn" value="$(arg respawn)"/>
    <arg name="rate_hz" value="$(arg rate_hz)"/>
    <arg name="observation_topic" value="camera/observation"/>
    <arg name="spin_topic" value="camera/spin"/>
    <arg name="tracker_prediction_topic"
         value="$(eval 'prediction' if tracker_filter == 'main' else 'trajectory_spin/prediction')"/>
    <arg name="tracker_state_topic"
         value="$(eval 'state' if tracker_filter == 'main' else 'trajectory_spin/state')"/>
  </include>

  <group ns="topspin">
    <node pkg="topspin" type="link_relay" name="link_relay" output="screen"
          respawn="$(arg respawn)"
          launch-prefix="$(find topspin)/scripts/realtime $(arg realtime_priority)">
      <param name="delay_s" value="$(arg link_delay_s)"/>
      <param name="loss" value="$(arg link_loss)"/>
      <param name="seed" value="$(arg link_seed)"/>
      <param name="clock_offset_s" value="$(arg clock_offset_s)"/>
      <param name="stats_file" value="$(arg relay_stats)"/>
      <param name="relay_spin" value="$(arg brand)"/>
      <remap from="~in" to="camera/observation"/>
      <remap from="~out" to="observation"/>
      <remap from="~spin_in" to="camera/spin"/>
      <remap from="~spin_out" to="spin"/>
    </node>
  </group>
</launch>
