<?xml version="1.0"?>
<!-- Records what a later tuning, audit or playback needs: observations, spin, filtered state,
     predictions, rebound parameters, simulator truth, tf and diagnostics.
     bag:=FILE (default ~/.ros/topspin_YYYY-MM-DD-HH-MM-SS.bag). -->
<launch>
  <arg name="bag" default="topspin"/>
  <arg name="extra_topics" default=""/>
  <node pkg="rosbag" type="record" name="topspin_record" output="screen"
        args="-O $(arg bag) /topspin/observation /topspin/spin /topspin/state /topspin/prediction
              /topspin/rebound/parameters /topspin/sim/truth /topspin/sim/true_state
              /topspin/sim/finished /tf /tf_static /diagnostics $(arg extra_topics)"/>
</launch>
