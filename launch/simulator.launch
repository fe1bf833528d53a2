<?xml version="1.0"?>
<!-- BallSimulator, the simulated scene (the cameras and, with brand:=true, the two pan-tilt
     heads), loaded into an existing nodelet manager in namespace `topspin`. Included by
     demo.launch (same manager as the pipeline) and by two_machines_camera.launch (the camera
     PC's manager, issue 19). render_images:=true: the stereo pair of every frame is rendered (and
     simulated time driven by the simulator; the including file sets /use_sim_time);
     brand:=true: also the heads' long-lens views (render_pantilt; launch/pantilt.launch loads
     the heads' trackers). observation_topic: where positions-mode observations go. -->
<launch>
  <arg name="manager" default="topspin_manager"/>
  <arg name="shots" default="0"/>
  <arg name="seed" default="1"/>
  <arg name="brand" default="false"/>
  <arg name="rate_hz" default="$(eval 120 if brand else 150)"/>
  <arg name="noise_sigma" default="0.002"/>
  <arg name="drop_prob" default="0.0"/>
  <arg name="outlier_prob" default="0.0"/>
  <arg name="publish_spin" default="false"/>
  <arg name="world" default="topspin"/>
  <arg name="setup" default="ittf"/>
  <arg name="start_delay" default="2.0"/>
  <arg name="wait_for_start" default="false"/>
  <arg name="gap_s" default="0.4"/>
  <arg name="render_images" default="$(arg brand)"/>
  <arg name="pantilt_trigger_offsets" default="0.0,0.5"/>
  <arg name="pantilt_trigger_jitter" default="0.0,0.1"/>
  <arg name="observation_topic" default="observation"/>
  <arg name="respawn" default="false"/>

  <group ns="topspin">
    <node pkg="nodelet" type="nodelet" name="ball_simulator"
          args="load topspin/BallSimulator $(arg manager)" output="screen"
          respawn="$(arg respawn)" launch-prefix="$(find topspin)/scripts/loader_guard">
      <rosparam command="load" file="$(find topspin)/config/simulator.yaml"/>
      <param name="cameras_file" value="$(find topspin)/config/cameras.yaml"/>
      <param name="shots" value="$(arg shots)"/>
      <param name="seed" value="$(arg seed)"/>
      <param name="rate_hz" value="$(arg rate_hz)"/>
      <param name="noise_sigma" value="$(arg noise_sigma)"/>
      <param name="drop_prob" value="$(arg drop_prob)"/>
      <param name="outlier_prob" value="$(arg outlier_prob)"/>
      <param name="publish_spin" value="$(arg publish_spin)"/>
      <param name="model" value="$(arg world)"/>
      <param name="setup" value="$(arg setup)"/>
      <param name="start_delay" value="$(arg start_delay)"/>
      <param name="wait_for_start" value="$(arg wait_for_start)"/>
      <param name="gap_s" value="$(arg gap_s)"/>
      <param name="render_images" value="$(arg render_images)"/>
      <!-- The heads themselves: /topspin/pantilt, loaded by launch/pantilt.launch. -->
      <param name="render_pantilt" value="$(arg brand)"/>
      <!-- brand: head 1's trigger phase (a simulation key: the private ~pantilt/ overrides) -->
      <param name="pantilt/trigger_offsets" value="$(arg pantilt_trigger_offsets)"/>
      <param name="pantilt/trigger_jitter" type="str" value="$(arg pantilt_trigger_jitter)"/>
      <remap from="observation" to="$(arg observation_topic)"/>
    </node>
  </group>
</launch>
