<?xml version="1.0"?>
<!-- Position vision: topspin/StereoTriangulation on the position cameras of
     config/cameras.yaml (topics <name>/image_raw and <name>/camera_info in namespace topspin),
     publishing /topspin/observation. Load into an existing manager with start_manager:=false.
     left_camera / right_camera: where the images of the cameras named stereo_left and
     stereo_right (config/cameras.yaml) really are (a namespace holding image_raw and
     camera_info; relative names resolve in topspin). camera_frames:=true also broadcasts the
     cameras' static frames from cameras_file (the robot; the simulator broadcasts its own). -->
<launch>
  <arg name="manager" default="topspin_manager"/>
  <arg name="start_manager" default="true"/>
  <arg name="cameras_file" default="$(find topspin)/config/cameras.yaml"/>
  <arg name="approximate_sync" default="false"/>
  <arg name="left_camera" default="stereo_left"/>
  <arg name="right_camera" default="stereo_right"/>
  <arg name="observation_topic" default="observation"/>
  <arg name="camera_frames" default="false"/>
  <!-- The <machine> (declared by the including file) the nodes run on; "" = where roslaunch runs. -->
  <arg name="machine" default=""/>
  <!-- respawn (default): a crashed manager is restarted, and the nodelet loaders reload their
       nodelets into it (scripts/loader_guard ends a loader whose manager is a new process, so
       that it is respawned). respawn:=false: the manager is `required`, so its death ends the
       launch and roslaunch names it ("REQUIRED process [...] has died!") instead of leaving
       loaders that "finished cleanly". -->
  <arg name="respawn" default="true"/>
  <group ns="topspin">
    <node if="$(arg start_manager)" pkg="nodelet" type="nodelet" name="$(arg manager)"
          args="manager" output="screen" respawn="$(arg respawn)"
          required="$(eval not respawn)" machine="$(arg machine)"/>
    <node pkg="nodelet" type="nodelet" name="stereo_triangulation"
          args="load topspin/StereoTriangulation $(arg manager)" output="screen"
          respawn="$(arg respawn)" machine="$(arg machine)"
          launch-prefix="$(find topspin)/scripts/loader_guard">
      <rosparam command="load" file="$(find topspin)/config/stereo_triangulation.yaml"/>
      <param name="cameras_file" value="$(arg cameras_file)"/>
      <param name="approximate_sync" value="$(arg approximate_sync)"/>
      <remap from="stereo_left/image_raw" to="$(arg left_camera)/image_raw"/>
      <remap from="stereo_left/camera_info" to="$(arg left_camera)/camera_info"/>
      <remap from="stereo_right/image_raw" to="$(arg right_camera)/image_raw"/>
      <remap from="stereo_right/camera_info" to="$(arg right_camera)/camera_info"/>
      <remap from="observation" to="$(arg observation_topic)"/>
    </node>
    <node if="$(arg camera_frames)" pkg="topspin" type="camera_frames_node" name="camera_frames"
          output="screen" respawn="$(arg respawn)" machine="$(arg machine)">
      <param name="cameras_file" value="$(arg cameras_file)"/>
    </node>
  </group>
</launch>
