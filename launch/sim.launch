<?xml version="1.0"?>
<!-- The simulated closed loop, no hardware: a simulated Crazyflie with mocap, the rectifier,
     and a scripted pilot on the gamepad topic.
       roslaunch cbf_teleop sim.launch scenario:=tube pilot:=circler
       roslaunch cbf_teleop sim.launch pilot:=none      (fly it yourself: joystick_node, joy) -->
<launch>
  <arg name="scenario" default="box" doc="box | tube | obstacle"/>
  <arg name="pilot" default="wall_pusher"
       doc="wall_pusher | novice | circler | rammer | expert | trimming_expert | bang_bang | yawing_slammer | script (script_file:=…) | none (joy from elsewhere)"/>
  <arg name="seed" default="1"/>
  <arg name="script_file" default=""
       doc="pilot:=script: a stick script, e.g. the falsifier's worst flight (falsify --out FILE)"/>
  <arg name="duration_s" default="0" doc="> 0: print the flight summary and stop after this long"/>
  <arg name="summary_file" default=""/>
  <arg name="rviz" default="false"/>
  <arg name="joystick" default="xbox360"/>
  <arg name="start" default="$(eval {'box': '[0.0, 0.0, 0.0]', 'tube': '[0.7, 0.0, 0.0]'}.get(scenario, '[0.73, 0.0, 0.0]'))"
       doc="where the vehicle stands on the floor [m]"/>
  <arg name="output" default="screen"/>
  <arg name="rectifier_launch_prefix" default="" doc="launch-prefix of rectifier_node (gdb, ...)"/>
  <arg name="lockstep" default="false"
       doc="true: simulated time on /clock, each pose waits for the rectifier (tests, fast runs)"/>

  <param if="$(arg lockstep)" name="/use_sim_time" value="true"/>

  <include file="$(find cbf_teleop)/launch/rectifier.launch">
    <arg name="scenario" value="$(arg scenario)"/>
    <arg name="joystick" value="$(arg joystick)"/>
    <arg name="rviz" value="$(arg rviz)"/>
    <arg name="output" value="$(arg output)"/>
    <arg name="launch_prefix" value="$(arg rectifier_launch_prefix)"/>
    <!-- The simulator subscribes to cmd_vel (the link) and has no emergency service. -->
    <arg name="emergency_service" value=""/>
  </include>

  <node name="quadrotor_sim_node" pkg="cbf_teleop" type="quadrotor_sim_node" output="screen"
        required="true" clear_params="true">
    <rosparam command="load" file="$(find cbf_teleop)/config/sim.yaml"/>
    <rosparam command="load" file="$(find cbf_teleop)/config/scenarios/$(arg scenario).yaml"/>
    <rosparam param="start_m" subst_value="true">$(arg start)</rosparam>
    <param name="start_yaw_deg" value="0.0"/>
    <param name="sim/seed" value="$(arg seed)"/>
    <param name="sim/duration_s" value="$(arg duration_s)"/>
    <param name="sim/summary_file" value="$(arg summary_file)"/>
    <param name="sim/lockstep" value="$(arg lockstep)"/>
    <remap from="rectifier_status" to="rectifier_node/status"/>
  </node>

  <node unless="$(eval pilot == 'none')" name="pilot_node" pkg="cbf_teleop" type="pilot_node"
        output="$(arg output)" clear_params="true">
    <rosparam command="load" file="$(find cbf_teleop)/config/crazyflie2.yaml"/>
    <rosparam command="load" file="$(find cbf_teleop)/config/joystick/$(arg joystick).yaml"/>
    <rosparam command="load" file="$(find cbf_teleop)/config/scenarios/$(arg scenario).yaml"/>
    <rosparam if="$(eval script_file != '')" command="load" file="$(arg script_file)"/>
    <param name="pilot/profile" value="$(arg pilot)"/>
    <param name="pilot/seed" value="$(arg seed)"/>
    <remap from="rectifier_status" to="rectifier_node/status"/>
  </node>
</launch>
