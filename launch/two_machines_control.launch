<?xml version="1.0"?>
<!-- The control PC of a two-machine run (scripts/two_machines, issue 19): the pipeline
     (pipeline.launch: TrajectoryPrediction, ReboundModel in topspin_manager, respawned) reading
     /topspin/observation (and, brand:=true, the brand spin /topspin/spin as its spin input, as
     the default demo) from the camera PC, the DemoScorer in the same manager, and the
     recorder of what crossed (scripts/two_machines_check record). The master runs here too. -->
<launch>
  <arg name="summary_json"/>
  <arg name="summary_table"/>
  <arg name="check_out"/>
  <arg name="realtime_priority" default="20"/>
  <!-- the whole system on the camera PC (default): the spin comes from the brand -->
  <arg name="brand" default="true"/>
  <!-- the image pipeline on the camera PC: simulated time, driven by the simulator there -->
  <arg name="render_images" default="$(arg brand)"/>
  <!-- "" (default): config/prediction.yaml's max_input_lag_s; a value overrides it (the
       driver's option max-input-lag-s, 3600, shows what the control side published without it) -->
  <arg name="max_input_lag_s" default=""/>

  <param if="$(arg render_images)" name="/use_sim_time" value="true"/>

  <include file="$(find topspin)/launch/pipeline.launch">
    <arg name="respawn" value="true"/>
    <arg name="realtime_priority" value="$(arg realtime_priority)"/>
    <arg name="spin_as_state" value="$(eval not brand)"/>
  </include>

  <group ns="topspin">
    <param if="$(eval max_input_lag_s != '')" name="trajectory_prediction/max_input_lag_s"
           value="$(arg max_input_lag_s)" type="double"/>
    <node pkg="nodelet" type="nodelet" name="demo_scorer"
          args="load topspin/DemoScorer topspin_manager" output="screen"
          launch-prefix="$(find topspin)/scripts/loader_guard">
      <rosparam command="load" file="$(find topspin)/config/demo_scorer.yaml"/>
      <param name="summary_json" value="$(arg summary_json)"/>
      <param name="summary_table" value="$(arg summary_table)"/>
    </node>
  </group>
  <node pkg="topspin" type="two_machines_check" name="two_machines_check"
        args="record $(arg check_out)" output="screen"/>
</launch>
