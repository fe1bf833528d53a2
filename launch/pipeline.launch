<?xml version="1.0"?>
<!-- The processing pipeline (TrajectoryPrediction + ReboundModel) in one nodelet manager, in
     namespace `topspin`. Included by robot.launch, demo.launch and playback.launch. -->
<launch>
  <arg name="manager" default="topspin_manager"/>
  <arg name="start_manager" default="true"/>
  <!-- respawn (default): a crashed manager is restarted, and the nodelet loaders reload their
       nodelets into it (scripts/loader_guard runs each loader without a bond, ends it when its
       manager is a new process so that it is respawned, and unloads the nodelet of a loader
       that died: docs/design/two_machines.md). respawn:=false: the manager is `required`, so its death ends the
       launch and roslaunch names it ("REQUIRED process [...] has died!") instead of leaving
       loaders that "finished cleanly". -->
  <arg name="respawn" default="true"/>
  <arg name="model" default="topspin"/>
  <!-- The lab's table and net: ittf | no_net | FILE.yaml (docs/design/contracts.md section 12). -->
  <arg name="setup" default="ittf"/>
  <arg name="prediction_params" default="$(find topspin)/config/prediction.yaml"/>
  <arg name="rebound_params" default="$(find topspin)/config/rebound.yaml"/>
  <arg name="observation_topic" default="observation"/>
  <arg name="spin_topic" default="spin"/>
  <arg name="spin_as_state" default="true"/>
  <arg name="manager_threads" default="4"/>
  <!-- SCHED_RR priority of the manager's threads (scripts/realtime; 0 = normal scheduling;
       without permission it warns and runs normally). The pipeline then takes a core as soon
       as a frame arrives instead of queueing behind other programs (docs/design/latency.md). -->
  <arg name="realtime_priority" default="20"/>
  <arg name="ns" default="topspin"/>
  <arg name="use_rebound_parameters" default="true"/>
  <!-- Bounce hypotheses in the filter (config/prediction.yaml bounce_hypotheses). -->
  <arg name="bounce_hypotheses" default="true"/>
  <!-- The <machine> (declared by the including file) the manager and nodelets run on;
       "" = where roslaunch runs. -->
  <arg name="machine" default=""/>

  <group ns="$(arg ns)">
    <node if="$(arg start_manager)" pkg="nodelet" type="nodelet" name="$(arg manager)"
          args="manager" output="screen" respawn="$(arg respawn)"
          required="$(eval not respawn)" machine="$(arg machine)"
          launch-prefix="$(find topspin)/scripts/realtime $(arg realtime_priority)">
      <param name="num_worker_threads" value="$(arg manager_threads)"/>
    </node>

    <node pkg="nodelet" type="nodelet" name="trajectory_prediction"
          args="load topspin/TrajectoryPrediction $(arg manager)" output="screen"
          respawn="$(arg respawn)" machine="$(arg machine)"
          launch-prefix="$(find topspin)/scripts/loader_guard">
      <rosparam command="load" file="$(arg prediction_params)"/>
      <param name="model" value="$(arg model)"/>
      <param name="setup" value="$(arg setup)"/>
      <param name="spin_as_state" value="$(arg spin_as_state)"/>
      <param name="use_rebound_parameters" value="$(arg use_rebound_parameters)"/>
      <param name="bounce_hypotheses" value="$(arg bounce_hypotheses)"/>
      <remap from="observation" to="$(arg observation_topic)"/>
      <remap from="spin" to="$(arg spin_topic)"/>
    </node>

    <node pkg="nodelet" type="nodelet" name="rebound_model"
          args="load topspin/ReboundModel $(arg manager)" output="screen"
          respawn="$(arg respawn)" machine="$(arg machine)"
          launch-prefix="$(find topspin)/scripts/loader_guard">
      <rosparam command="load" file="$(arg rebound_params)"/>
      <param name="model" value="$(arg model)"/>
      <param name="setup" value="$(arg setup)"/>
    </node>
  </group>
</launch>
