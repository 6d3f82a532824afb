<?xml version="1.0"?>
<!-- The safety rectifier with its configuration. Included by teleop.launch, sim.launch and
     replay.launch; usable alone with any joy and pose publisher:
       roslaunch cbf_teleop rectifier.launch scenario:=box
     Topics (node-relative, remappable): joy, pose in; cmd_vel, ~status, ~markers out. -->
<launch>
  <arg name="scenario" default="box"
       doc="box | tube | obstacle (a file in config/scenarios/) | next: the pilot's next one by
            the curriculum (pilot_name, database, curriculum)"/>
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
  <arg name="link_check" default="cmd_vel_subscriber"
       doc="cmd_vel_subscriber | none: the link to the vehicle is needed to arm, its loss is a failsafe"/>
  <arg name="link_topic" default=""
       doc="a topic the driver publishes only while linked (crazyflie_ros: rssi), or empty"/>
  <arg name="link_ready_service" default=""
       doc="a crazyflie_driver/UpdateParams service the driver answers only once it forwards
            cmd_vel (crazyflie_ros: update_params), or empty"/>
  <arg name="emergency_service" default="emergency" doc="called on EMERGENCY; empty: none"/>
  <arg name="required" default="true" doc="true: the launch ends when the rectifier ends"/>
  <arg name="respawn" default="false" doc="true: restarted (DISARMED, zero thrust) if it dies"/>
  <arg name="roll_trim_deg" default="0.0" doc="added to cmd_vel's roll while thrust > 0 [deg]"/>
  <arg name="pitch_trim_deg" default="0.0" doc="added to cmd_vel's pitch while thrust > 0 [deg]"/>
  <!-- Pilot training (doc/training.md). -->
  <arg name="pilot_name" default="unknown" doc="who flies: recorded with every round"/>
  <arg name="database" default="" doc="the lab's training log (SQLite file); empty: no log"/>
  <arg name="vehicle_name" default="crazyflie" doc="which vehicle, unique within a lab"/>
  <arg name="rumble" default="false" doc="true: rumble the gamepad while the rectifier overrides"/>
  <arg name="feedback_topic" default="joy/set_feedback"
       doc="sensor_msgs/JoyFeedbackArray for the rumble: joy's and joystick_node's set_feedback"/>
  <arg name="curriculum" default="" doc="with scenario:=next: the curriculum that picks it"/>

  <!-- clear_params: a parameter this launch does not set must not survive from an earlier run on
       the same roscore (a deleted mass_kg would otherwise start with the old value). -->
  <node name="rectifier_node" pkg="cbf_teleop" type="rectifier_node" output="$(arg output)"
        launch-prefix="$(arg launch_prefix)"
        required="$(arg required)" respawn="$(arg respawn)" clear_params="true">
    <rosparam command="load" file="$(arg vehicle_file)"/>
    <rosparam command="load" file="$(arg rectifier_file)"/>
    <rosparam command="load" file="$(arg joystick_file)"/>
    <rosparam unless="$(eval scenario == 'next')" command="load" file="$(arg scenario_file)"/>
    <param if="$(eval scenario == 'next')" name="scenario" type="yaml"
           command="$(find cbf_teleop)/scripts/training_next.py --print scenario --db '$(arg database)'
                    --pilot '$(arg pilot_name)' --curriculum '$(arg curriculum)'"/>
    <rosparam command="load" file="$(find cbf_teleop)/config/training.yaml"/>
    <param name="training/database" type="str" value="$(arg database)"/>
    <param name="training/pilot_name" type="str" value="$(arg pilot_name)"/>
    <param name="training/vehicle_name" type="str" value="$(arg vehicle_name)"/>
    <param name="training/rumble/enabled" value="$(arg rumble)"/>
    <param name="node/trigger" value="$(arg trigger)"/>
    <param name="node/link_check" value="$(arg link_check)"/>
    <param name="node/link_topic" value="$(arg link_topic)"/>
    <param name="node/link_ready_service" value="$(arg link_ready_service)"/>
    <param name="node/emergency_service" value="$(arg emergency_service)"/>
    <param name="node/roll_trim_deg" value="$(arg roll_trim_deg)"/>
    <param name="node/pitch_trim_deg" value="$(arg pitch_trim_deg)"/>
    <remap from="joy" to="$(arg joy_topic)"/>
    <remap from="pose" to="$(arg pose_topic)"/>
    <remap from="cmd_vel" to="$(arg cmd_vel_topic)"/>
    <remap from="joy/set_feedback" to="$(arg feedback_topic)"/>
  </node>

  <node if="$(arg rviz)" name="rviz" pkg="rviz" type="rviz" clear_params="true"
        args="-d $(find cbf_teleop)/config/cbf_teleop.rviz"/>
</launch>
