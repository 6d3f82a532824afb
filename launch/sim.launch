<?xml version="1.0"?>
<!-- The simulated closed loop, no hardware: a simulated Crazyflie with mocap, the rectifier,
     and a scripted pilot on the gamepad topic.
       roslaunch cbf_teleop sim.launch scenario:=tube pilot:=circler
       roslaunch cbf_teleop sim.launch pilot:=none      (fly it yourself: joystick_node, joy)
     Practice rounds into a training log (doc/training.md), the scenario picked by a curriculum:
       roslaunch cbf_teleop sim.launch pilot:=none pilot_name:=ada database:=$HOME/lab.sqlite \
         curriculum:=$(rospack find cbf_teleop)/config/curriculum.yaml scenario:=next -->
<launch>
  <arg name="scenario" default="box"
       doc="box | tube | obstacle | next (the pilot's next by the curriculum)"/>
  <arg name="pilot_name" default="unknown" doc="who flies (the training log); pilot:= is the script"/>
  <arg name="database" default="" doc="the lab's training log (SQLite file); empty: none"/>
  <arg name="vehicle_name" default="sim" doc="the vehicle's name in the training log"/>
  <arg name="curriculum" default="" doc="with scenario:=next: the curriculum that picks it"/>
  <arg name="rumble" default="false" doc="true: rumble the gamepad while the rectifier overrides"/>
  <arg name="next_scenario_command"
       value="$(find cbf_teleop)/scripts/training_next.py --print scenario --db '$(arg database)'
              --pilot '$(arg pilot_name)' --curriculum '$(arg curriculum)'"/>
  <arg name="pilot" default="wall_pusher"
       doc="wall_pusher | novice | circler | rammer | expert | trimming_expert | bang_bang | yawing_slammer | script (script_file:=…) | none (joy from elsewhere)"/>
  <arg name="seed" default="1"/>
  <arg name="script_file" default=""
       doc="pilot:=script: a stick script, e.g. the falsifier's worst flight (falsify --out FILE)"/>
  <arg name="duration_s" default="0" doc="> 0: print the flight summary and stop after this long"/>
  <arg name="summary_file" default=""/>
  <arg name="rviz" default="false"/>
  <arg name="joystick" default="xbox360"/>
  <arg name="start" default=""
       doc="where the vehicle stands on the floor, e.g. '[0.5, 0.0, 0.0]' [m] (default: the scenario's sim_start_m)"/>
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
    <arg name="pilot_name" value="$(arg pilot_name)"/>
    <arg name="database" value="$(arg database)"/>
    <arg name="vehicle_name" value="$(arg vehicle_name)"/>
    <arg name="curriculum" value="$(arg curriculum)"/>
    <arg name="rumble" value="$(arg rumble)"/>
  </include>

  <node name="quadrotor_sim_node" pkg="cbf_teleop" type="quadrotor_sim_node" output="screen"
        required="true" clear_params="true">
    <rosparam command="load" file="$(find cbf_teleop)/config/sim.yaml"/>
    <rosparam unless="$(eval scenario == 'next')" command="load"
              file="$(find cbf_teleop)/config/scenarios/$(arg scenario).yaml"/>
    <param if="$(eval scenario == 'next')" name="scenario" type="yaml"
           command="$(arg next_scenario_command)"/>
    <rosparam if="$(eval start != '')" param="scenario/sim_start_m" subst_value="true">$(arg start)</rosparam>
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
    <rosparam unless="$(eval scenario == 'next')" command="load"
              file="$(find cbf_teleop)/config/scenarios/$(arg scenario).yaml"/>
    <param if="$(eval scenario == 'next')" name="scenario" type="yaml"
           command="$(arg next_scenario_command)"/>
    <rosparam if="$(eval script_file != '')" command="load" file="$(arg script_file)"/>
    <param name="pilot/profile" value="$(arg pilot)"/>
    <param name="pilot/seed" value="$(arg seed)"/>
    <remap from="rectifier_status" to="rectifier_node/status"/>
  </node>
</launch>
