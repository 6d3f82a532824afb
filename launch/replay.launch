<?xml version="1.0"?>
<!-- Plays a recorded flight through the live rectifier (sim time from the bag's clock), to
   watch it in rviz or to try another scenario or configuration on the same pilot inputs:
     roslaunch cbf_teleop replay.launch bag:=$HOME/flight.bag scenario:=box rviz:=true
   The bag's own outputs (/rectifier_node/*, /cmd_vel) are remapped under /recorded so that they
   do not mix with the live node's; compare /recorded/rectifier_node/status with
   /rectifier_node/status. This replays in real (sim) time through ROS, so the live node's ticks
   fall where the timer puts them: for a bit-for-bit regression check use the offline tool,
     rosrun cbf_teleop rectifier_replay flight.bag -->
<launch>
  <arg name="bag" doc="the bag to play (absolute path)"/>
  <arg name="scenario" default="box" doc="box | tube | obstacle (a file in config/scenarios/)"/>
  <arg name="scenario_file" default="$(find cbf_teleop)/config/scenarios/$(arg scenario).yaml"/>
  <arg name="joystick" default="xbox360"/>
  <arg name="rviz" default="false"/>
  <arg name="rate" default="1.0" doc="playback speed factor"/>
  <arg name="start_s" default="0.0" doc="start this far into the bag [s]"/>
  <arg name="joy_topic" default="/joy" doc="the pilot's joy topic as recorded"/>
  <arg name="pose_topic" default="/pose" doc="the mocap pose topic as recorded"/>
  <arg name="recorded_ns" default="/recorded" doc="where the bag's own outputs go"/>
  <arg name="output" default="screen"/>

  <param name="use_sim_time" value="true"/>

  <node name="replay_player" pkg="rosbag" type="play" output="$(arg output)" required="true"
        clear_params="true"
        args="--clock --rate=$(arg rate) --start=$(arg start_s) $(arg bag)
              /rectifier_node/status:=$(arg recorded_ns)/rectifier_node/status
              /rectifier_node/config:=$(arg recorded_ns)/rectifier_node/config
              /rectifier_node/markers:=$(arg recorded_ns)/rectifier_node/markers
              /rectifier_node/markers_static:=$(arg recorded_ns)/rectifier_node/markers_static
              /cmd_vel:=$(arg recorded_ns)/cmd_vel
              /diagnostics:=$(arg recorded_ns)/diagnostics"/>

  <include file="$(find cbf_teleop)/launch/rectifier.launch">
    <arg name="scenario" value="$(arg scenario)"/>
    <arg name="scenario_file" value="$(arg scenario_file)"/>
    <arg name="joystick" value="$(arg joystick)"/>
    <arg name="rviz" value="$(arg rviz)"/>
    <arg name="joy_topic" value="$(arg joy_topic)"/>
    <arg name="pose_topic" value="$(arg pose_topic)"/>
    <arg name="output" value="$(arg output)"/>
    <!-- Nothing flies: no link to wait for, no driver to call. -->
    <arg name="link_check" value="none"/>
    <arg name="emergency_service" value=""/>
  </include>
</launch>
