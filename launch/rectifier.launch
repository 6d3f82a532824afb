<?xml version="1.0"?>
<!-- The safety rectifier with its configuration. Included by teleop.launch, sim.launch and
     replay.launch; usable alone with any joy and pose publisher:
       roslaunch cbf_teleop rectifier.launch scenario:=box
     Topics (node-relative, remappable): joy, pose in; cmd_vel, ~status, ~markers out. -->
<launch>
  <arg name="scenario" default="box" doc="box | tube | obstacle (a file in config/scenarios/)"/>
  <arg name="scenario_file" default="$(find cbf_teleop)/config/scenarios/$(arg scenario).yaml"
       doc="or any scenario file of your own"/>
  <arg name="vehicle_file" default="$(find cbf_teleop)/config/crazyflie2.yaml"/>
  <arg name="rectifier_file" default="$(find cbf_teleop)/config/rectifier.yaml"/>
  <arg name="joystick" default="xbox360" doc="xbox360 | f310_directinput (config/joystick/)"/>
  <arg name="joystick_file" default="$(find cbf_teleop)/config/joystick/$(arg joystick).yaml"/>
  <arg name="rviz" default="false"/>
  <arg name="joy_topic" default="joy"/>
  <arg name="pose_topic" default="pose"/>
  <arg name="cmd_vel_topic" default="cmd_vel"/>
  <arg name="output" default="screen"/>
  <arg name="trigger" default="pose"
       doc="pose (step on every pose; the timer steps when poses stop) | timer (rate_hz only)"/>
  <arg name="launch_prefix" default="" doc="e.g. 'gdb -ex run --args' or 'valgrind'"/>

  <node name="rectifier_node" pkg="cbf_teleop" type="rectifier_node" output="$(arg output)"
        launch-prefix="$(arg launch_prefix)"
        required="true">
    <rosparam command="load" file="$(arg vehicle_file)"/>
    <rosparam command="load" file="$(arg rectifier_file)"/>
    <rosparam command="load" file="$(arg joystick_file)"/>
    <rosparam command="load" file="$(arg scenario_file)"/>
    <param name="node/trigger" value="$(arg trigger)"/>
    <remap from="joy" to="$(arg joy_topic)"/>
    <remap from="pose" to="$(arg pose_topic)"/>
    <remap from="cmd_vel" to="$(arg cmd_vel_topic)"/>
  </node>

  <node if="$(arg rviz)" name="rviz" pkg="rviz" type="rviz"
        args="-d $(find cbf_teleop)/config/cbf_teleop.rviz"/>
</launch>
