<?xml version="1.0"?>
<!-- Plays a recorded bag (record.launch) through the pipeline with simulated time: the bag's
     /topspin/observation and /topspin/spin drive a fresh TrajectoryPrediction and ReboundModel;
     the recorded outputs are remapped away (to /recorded/...) so they do not mix with the new.
     bag:=FILE (required), model:=PRESET or FILE.yaml (e.g. from `topspin tune`), rate:=1.0,
     rviz:=false, max_input_lag_s:=3600 (the freshness gate, docs/parameters.md: offline
     every observation gets its prediction, however rosbag play's pacing jitters on a loaded
     machine; 0.1, the live robot's value, to see what a live run would have held back). -->
<launch>
  <arg name="bag"/>
  <arg name="rate" default="1.0"/>
  <arg name="rviz" default="false"/>
  <arg name="model" default="topspin"/>
  <!-- The lab's table and net: ittf | no_net | FILE.yaml (docs/design/contracts.md section 12). -->
  <arg name="setup" default="ittf"/>
  <arg name="start_delay" default="1.0"/>
  <param name="/use_sim_time" value="true"/>

  <arg name="max_input_lag_s" default="3600"/>
  <include file="$(find topspin)/launch/pipeline.launch">
    <arg name="model" value="$(arg model)"/>
    <arg name="setup" value="$(arg setup)"/>
  </include>
  <!-- After the include: overrides config/prediction.yaml's value. -->
  <param name="/topspin/trajectory_prediction/max_input_lag_s" value="$(arg max_input_lag_s)"
         type="double"/>

  <node pkg="rosbag" type="play" name="topspin_play" output="screen" required="true"
        args="--clock -r $(arg rate) -d $(arg start_delay) $(arg bag)">
    <remap from="/topspin/state" to="/recorded/state"/>
    <remap from="/topspin/prediction" to="/recorded/prediction"/>
    <remap from="/topspin/rebound/parameters" to="/recorded/rebound/parameters"/>
  </node>

  <node if="$(arg rviz)" pkg="rviz" type="rviz" name="rviz"
        args="-d $(find topspin)/rviz/topspin.rviz"/>
</launch>
