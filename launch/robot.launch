<?xml version="1.0"?>
<!-- The robot: real inputs (BallObservation from the stereo system on `observation_topic`, spin
     on `spin_topic`), one nodelet manager, the prediction and rebound nodelets, optional rviz.
     Topics are remappable by argument; respawn:=true restarts a crashed manager or nodelet.
     Across machines (camera PC / control PC) set ROS_MASTER_URI and ROS_IP as usual and pass
     machine:=NAME to run the pipeline on a declared <machine>. -->
<launch>
  <arg name="respawn" default="true"/>
  <arg name="model" default="topspin"/>
  <arg name="observation_topic" default="/topspin/observation"/>
  <arg name="spin_topic" default="/topspin/spin"/>
  <arg name="spin_as_state" default="true"/>
  <arg name="cameras" default="$(find topspin)/config/cameras.yaml"/>
  <arg name="rviz" default="false"/>

  <include file="$(find topspin)/launch/pipeline.launch">
    <arg name="respawn" value="$(arg respawn)"/>
    <arg name="model" value="$(arg model)"/>
    <arg name="observation_topic" value="$(arg observation_topic)"/>
    <arg name="spin_topic" value="$(arg spin_topic)"/>
    <arg name="spin_as_state" value="$(arg spin_as_state)"/>
  </include>

  <node if="$(arg rviz)" pkg="rviz" type="rviz" name="rviz"
        args="-d $(find topspin)/rviz/topspin.rviz"/>
</launch>
