<?xml version="1.0"?>
<!-- Position vision: topspin/StereoTriangulation on the position cameras of
     config/cameras.yaml (topics <name>/image_raw and <name>/camera_info in namespace topspin),
     publishing /topspin/observation. Load into an existing manager with start_manager:=false. -->
<launch>
  <arg name="manager" default="topspin_manager"/>
  <arg name="start_manager" default="true"/>
  <arg name="cameras_file" default="$(find topspin)/config/cameras.yaml"/>
  <arg name="approximate_sync" default="false"/>
  <arg name="respawn" default="false"/>
  <group ns="topspin">
    <node if="$(arg start_manager)" pkg="nodelet" type="nodelet" name="$(arg manager)"
          args="manager" output="screen" respawn="$(arg respawn)"/>
    <node pkg="nodelet" type="nodelet" name="stereo_triangulation"
          args="load topspin/StereoTriangulation $(arg manager)" output="screen"
          respawn="$(arg respawn)">
      <rosparam command="load" file="$(find topspin)/config/stereo_triangulation.yaml"/>
      <param name="cameras_file" value="$(arg cameras_file)"/>
      <param name="approximate_sync" value="$(arg approximate_sync)"/>
    </node>
  </group>
</launch>
