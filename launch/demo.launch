<?xml version="1.0"?>
<!-- The simulated scene through the full pipeline: BallSimulator, TrajectoryPrediction,
     ReboundModel (and the DemoScorer when summary_json is given) in one nodelet manager.
     rviz:=true to watch. shots:=0 flies forever.
     render_images:=true: the image mode; the simulator renders the stereo pair of each frame,
     topspin/StereoTriangulation (launch/stereo.launch, same manager) turns it into
     /topspin/observation, and the run is on simulated time driven by the simulator.
     brand:=true: spin from the brand (001): the simulator's two pan-tilt heads
     (render_pantilt), their trackers and SpinEstimation (launch/pantilt.launch); implies the
     image mode at 120 Hz, the EKF takes /topspin/spin as input. -->
<launch>
  <arg name="rviz" default="false"/>
  <arg name="shots" default="0"/>
  <arg name="seed" default="1"/>
  <arg name="brand" default="false"/>
  <arg name="rate_hz" default="$(eval 120 if brand else 150)"/>
  <arg name="noise_sigma" default="0.002"/>
  <arg name="drop_prob" default="0.0"/>
  <arg name="outlier_prob" default="0.0"/>
  <arg name="publish_spin" default="false"/>
  <arg name="spin_as_state" default="$(eval not brand)"/>
  <arg name="model" default="topspin"/>
  <!-- The lab's table and net: ittf | no_net | FILE.yaml (docs/design/contracts.md section 12). -->
  <arg name="setup" default="ittf"/>
  <!-- The simulated world's model (what the pipeline must discover); default: the same. -->
  <arg name="world" default="$(arg model)"/>
  <arg name="start_delay" default="2.0"/>
  <!-- true: the simulator flies nothing until a message on /topspin/sim/start (tests start
       the shots once every subscriber they need is connected); start_delay is then unused -->
  <arg name="wait_for_start" default="false"/>
  <arg name="gap_s" default="0.4"/>
  <arg name="summary_json" default=""/>
  <arg name="summary_table" default=""/>
  <arg name="respawn" default="false"/>
  <arg name="use_rebound_parameters" default="true"/>
  <arg name="bounce_hypotheses" default="true"/>
  <arg name="render_images" default="$(arg brand)"/>
  <!-- brand: the pan-tilt heads' trigger phases (share of the frame period, per head) -->
  <arg name="pantilt_trigger_offsets" default="0.0,0.5"/>
  <!-- brand: every head's frame i exposed entry (i mod n) earlier, share of the frame period -->
  <arg name="pantilt_trigger_jitter" default="0.0,0.1"/>
  <!-- SCHED_RR priority of the nodelet manager (pipeline.launch; 0 = normal scheduling). -->
  <arg name="realtime_priority" default="20"/>
  <!-- Return planning (topspin/ReturnPlanner): a racket command for every flight, re-planned at
       most every return_replan_period s; the DemoScorer executes it on the true ball. -->
  <arg name="return_planning" default="true"/>
  <arg name="return_replan_period" default="0.05"/>

  <param if="$(arg render_images)" name="/use_sim_time" value="true"/>

  <include file="$(find topspin)/launch/pipeline.launch">
    <arg name="respawn" value="$(arg respawn)"/>
    <arg name="model" value="$(arg model)"/>
    <arg name="setup" value="$(arg setup)"/>
    <arg name="spin_as_state" value="$(arg spin_as_state)"/>
    <arg name="use_rebound_parameters" value="$(arg use_rebound_parameters)"/>
    <arg name="bounce_hypotheses" value="$(arg bounce_hypotheses)"/>
    <arg name="realtime_priority" value="$(arg realtime_priority)"/>
  </include>

  <include if="$(arg brand)" file="$(find topspin)/launch/pantilt.launch">
    <arg name="respawn" value="$(arg respawn)"/>
    <arg name="model" value="$(arg model)"/>
    <arg name="setup" value="$(arg setup)"/>
    <arg name="rate_hz" value="$(arg rate_hz)"/>
  </include>

  <include if="$(arg render_images)" file="$(find topspin)/launch/stereo.launch">
    <arg name="start_manager" value="false"/>
    <arg name="respawn" value="$(arg respawn)"/>
  </include>

  <include file="$(find topspin)/launch/simulator.launch">
    <arg name="shots" value="$(arg shots)"/>
    <arg name="seed" value="$(arg seed)"/>
    <arg name="brand" value="$(arg brand)"/>
    <arg name="rate_hz" value="$(arg rate_hz)"/>
    <arg name="noise_sigma" value="$(arg noise_sigma)"/>
    <arg name="drop_prob" value="$(arg drop_prob)"/>
    <arg name="outlier_prob" value="$(arg outlier_prob)"/>
    <arg name="publish_spin" value="$(arg publish_spin)"/>
    <arg name="world" value="$(arg world)"/>
    <arg name="setup" value="$(arg setup)"/>
    <arg name="start_delay" value="$(arg start_delay)"/>
    <arg name="wait_for_start" value="$(arg wait_for_start)"/>
    <arg name="gap_s" value="$(arg gap_s)"/>
    <arg name="render_images" value="$(arg render_images)"/>
    <arg name="pantilt_trigger_offsets" value="$(arg pantilt_trigger_offsets)"/>
    <arg name="pantilt_trigger_jitter" value="$(arg pantilt_trigger_jitter)"/>
  </include>

  <group ns="topspin">
    <node if="$(arg return_planning)" pkg="nodelet" type="nodelet" name="return_planner"
          args="load topspin/ReturnPlanner topspin_manager" output="screen"
          launch-prefix="$(find topspin)/scripts/loader_guard">
      <rosparam command="load" file="$(find topspin)/config/return_planner.yaml"/>
      <param name="model" value="$(arg model)"/>
      <param name="setup" value="$(arg setup)"/>
      <param name="replan_period" value="$(arg return_replan_period)"/>
    </node>

    <node if="$(eval summary_json != '')" pkg="nodelet" type="nodelet" name="demo_scorer"
          args="load topspin/DemoScorer topspin_manager" output="screen"
          launch-prefix="$(find topspin)/scripts/loader_guard">
      <rosparam command="load" file="$(find topspin)/config/demo_scorer.yaml"/>
      <param name="summary_json" value="$(arg summary_json)"/>
      <param name="summary_table" value="$(arg summary_table)"/>
    </node>
  </group>

  <node if="$(arg rviz)" pkg="rviz" type="rviz" name="rviz"
        args="-d $(find topspin)/rviz/topspin.rviz"/>
</launch>
