<?xml version="1.0"?>
<!-- The camera PC of a two-machine run (scripts/two_machines, issue 19; docs/design/two_machines.md):
     its own nodelet manager (camera_manager, respawned when it dies) with the BallSimulator (the
     cameras: positions, or with render_images:=true the stereo images and StereoTriangulation)
     publishing on camera/observation, and the link relay
     (scripts/link_relay) that holds link_delay_s, drops link_loss and shifts the stamps by
     clock_offset_s (the camera PC's clock) before the observations cross to the control PC as
     /topspin/observation. Started with ROS_IP set to the camera PC's address and ROS_MASTER_URI
     at the control PC's master. -->
<launch>
  <arg name="shots" default="8"/>
  <arg name="seed" default="1"/>
  <arg name="rate_hz" default="150"/>
  <arg name="link_delay_s" default="0.0"/>
  <arg name="link_loss" default="0.0"/>
  <arg name="link_seed" default="1"/>
  <arg name="clock_offset_s" default="0.0"/>
  <arg name="relay_stats" default=""/>
  <arg name="respawn" default="true"/>
  <arg name="realtime_priority" default="20"/>
  <!-- true: the image pipeline; the simulator renders the stereo pair of each frame and drives
       /clock (simulated time), StereoTriangulation (here, on the camera PC) triangulates it -->
  <arg name="render_images" default="false"/>

  <param if="$(arg render_images)" name="/use_sim_time" value="true"/>

  <group ns="topspin">
    <!-- SCHED_RR like the control PC's manager (scripts/realtime; 0 = normal scheduling) -->
    <node pkg="nodelet" type="nodelet" name="camera_manager" args="manager" output="screen"
          respawn="$(arg respawn)"
          launch-prefix="$(find topspin)/scripts/realtime $(arg realtime_priority)"/>
    <node pkg="nodelet" type="nodelet" name="ball_simulator"
          args="load topspin/BallSimulator camera_manager" output="screen"
          respawn="$(arg respawn)" launch-prefix="$(find topspin)/scripts/loader_guard">
      <rosparam command="load" file="$(find topspin)/config/simulator.yaml"/>
      <param name="cameras_file" value="$(find topspin)/config/cameras.yaml"/>
      <param name="shots" value="$(arg shots)"/>
      <param name="seed" value="$(arg seed)"/>
      <param name="rate_hz" value="$(arg rate_hz)"/>
      <!-- the control PC starts the shots once its side is connected (a latched sim/start) -->
      <param name="wait_for_start" value="true"/>
      <param name="render_images" value="$(arg render_images)"/>
      <remap from="observation" to="camera/observation"/>
    </node>
    <node if="$(arg render_images)" pkg="nodelet" type="nodelet" name="stereo_triangulation"
          args="load topspin/StereoTriangulation camera_manager" output="screen"
          respawn="$(arg respawn)" launch-prefix="$(find topspin)/scripts/loader_guard">
      <rosparam command="load" file="$(find topspin)/config/stereo_triangulation.yaml"/>
      <param name="cameras_file" value="$(find topspin)/config/cameras.yaml"/>
      <remap from="observation" to="camera/observation"/>
    </node>
    <node pkg="topspin" type="link_relay" name="link_relay" output="screen"
          respawn="$(arg respawn)"
          launch-prefix="$(find topspin)/scripts/realtime $(arg realtime_priority)">
      <param name="delay_s" value="$(arg link_delay_s)"/>
      <param name="loss" value="$(arg link_loss)"/>
      <param name="seed" value="$(arg link_seed)"/>
      <param name="clock_offset_s" value="$(arg clock_offset_s)"/>
      <param name="stats_file" value="$(arg relay_stats)"/>
      <remap from="~in" to="camera/observation"/>
      <remap from="~out" to="observation"/>
    </node>
  </group>
</launch>
