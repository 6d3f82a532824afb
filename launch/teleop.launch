<?xml version="1.0"?>
<!-- Flight day: a real Crazyflie through crazyflie_ros, a real gamepad through the `joy` driver,
     and a mocap driver publishing geometry_msgs/PoseStamped. crazyflie_ros and joy are not in
     Debian: scripts/get_drivers.sh puts them in your workspace (doc/flight_day.md).
       roslaunch cbf_teleop teleop.launch scenario:=box uri:=radio://0/80/2M
     Practice rounds (doc/training.md): pilot_name:=ada database:=$HOME/lab.sqlite, with
     rumble:=true for the haptic cue and curriculum:=FILE scenario:=next for the next level.
     flight_day_check prints one line for each piece that is not installed and, after 10 s, for
     each connection that is not there; the rectifier refuses to arm without the link.

     Who stops first, and what the vehicle does (doc/flight_day.md):
     * the rectifier (Ctrl-C, rosnode kill, a crash): not required here, so the driver stays up.
       On SIGINT/SIGTERM/rosnode kill it publishes zero thrust for node.shutdown_zero_s (0.5 s)
       before it exits; after a crash it sends nothing, the firmware levels out after 0.5 s and
       stops the motors after 2 s, and the respawned rectifier (DISARMED) sends zero as soon as
       it is up.
     * the driver: the rectifier sees cmd_vel lose its subscriber (link lost failsafe, and with
       link_topic the rssi stop) and disarms when a link comes back, so a restarted driver gets
       zero thrust. A driver patched by scripts/get_drivers.sh sends zero thrust on its way out;
       an unpatched one sends nothing (firmware: level after 0.5 s, motors off after 2 s).
     * the gamepad driver: joystick-lost failsafe (hold the height, land, disarm).
     * roslaunch stop (Ctrl-C here): roslaunch signals every node at once, so which of the above
       happens first is a race; the patched driver's own zero covers it. Stop the rectifier first
       (rosnode kill /crazyflie/rectifier_node) to land on its zero.

     One station, one ROS graph (doc/flight_day.md, "Two stations in one lab"): ROS 1 lets any
     node publish on any topic, and a second gamepad on joy or a second mocap bridge on pose is
     refused at arming and ignored in flight, by name. Keep stations apart: a roscore per station
     (export ROS_MASTER_URI=http://<this station>:11311 and ROS_IP=<its address> in every
     terminal of it), and with one roscore for several vehicles a namespace per vehicle
     (ROS_NAMESPACE, or this file included in a <group ns="...">) and a pose_topic of its own. -->
<launch>
  <arg name="scenario" default="box" doc="box | tube | obstacle | next (by the curriculum)"/>
  <arg name="uri" default="radio://0/80/2M"/>
  <arg name="pilot_name" default="unknown" doc="who flies (the training log)"/>
  <arg name="database" default="" doc="the lab's training log (SQLite file); empty: none"/>
  <arg name="vehicle_name" default="$(arg uri)" doc="the vehicle's name in the training log"/>
  <arg name="curriculum" default="" doc="with scenario:=next: the curriculum that picks it"/>
  <arg name="rumble" default="false"
       doc="true: rumble the gamepad while the rectifier overrides (joy's dev_ff, or joystick_node)"/>
  <arg name="joy_dev" default="/dev/input/js0"/>
  <arg name="joy_dev_ff" default=""
       doc="joy's force-feedback device; empty: the pad's own event device, if it has one (joy's
            default /dev/input/event0 may be any other input device)"/>
  <arg name="joystick" default="xbox360" doc="xbox360 | f310_directinput"/>
  <arg name="pose_topic" default="/vrpn_client_node/crazyflie/pose"
       doc="the mocap driver's PoseStamped topic (vrpn_client_ros, mocap_optitrack, ...)"/>
  <arg name="use_joy_package" default="true"
       doc="false: use this package's joystick_node (Linux joystick API) instead of joy"/>
  <arg name="rviz" default="false"/>
  <arg name="crazyflie_driver" default="true"
       doc="false: start everything but crazyflie_ros (e.g. to check this file without it)"/>
  <arg name="roll_trim_deg" default="0.0"
       doc="crazyflie_add's roll_trim, given to the rectifier instead (it adds it to cmd_vel)"/>
  <arg name="pitch_trim_deg" default="0.0" doc="crazyflie_add's pitch_trim, likewise"/>
  <arg name="link_topic" default="rssi"
       doc="a topic crazyflie_server publishes only while linked (rssi: every radio ack, needs
            enable_logging); empty: the cmd_vel subscriber alone"/>

  <!-- crazyflie_ros' own crazyflie_server.launch and crazyflie_add.launch, written out so that
       a missing crazyflie_driver is one error line instead of a launch that does not parse.
       The driver's trims stay 0: crazyflie_server would add them after the rectifier, which
       would not know; roll_trim_deg / pitch_trim_deg go to the rectifier instead. -->
  <node if="$(arg crazyflie_driver)" pkg="crazyflie_driver" type="crazyflie_server"
        name="crazyflie_server" output="screen" clear_params="true"/>

  <group ns="crazyflie">
    <!-- The vehicle, added with this package's settings; a vehicle switched on late is added
         again with the same settings by
           roslaunch cbf_teleop crazyflie_add.launch uri:=radio://0/80/2M -->
    <include if="$(arg crazyflie_driver)" file="$(find cbf_teleop)/launch/crazyflie_add.launch">
      <arg name="uri" value="$(arg uri)"/>
    </include>

    <node if="$(arg use_joy_package)" name="joy" pkg="joy" type="joy_node" output="screen"
          clear_params="true">
      <param name="dev" value="$(arg joy_dev)"/>
      <param name="dev_ff" value="$(arg joy_dev_ff)"/>
      <param name="autorepeat_rate" value="50"/>
      <!-- Report the sticks' positions at open instead of 0.0 until they move (the rectifier
           still requires the thrust stick seen at its bottom before it arms). -->
      <param name="default_trig_val" value="true"/>
    </node>
    <node unless="$(arg use_joy_package)" name="joystick_node" pkg="cbf_teleop"
          type="joystick_node" output="screen" clear_params="true">
      <param name="dev" value="$(arg joy_dev)"/>
      <param name="autorepeat_rate_hz" value="50"/>
    </node>

    <!-- Not required: a rectifier that dies must not take the driver with it (nobody could
         send the zero then). Respawned, it starts DISARMED and publishes zero thrust. -->
    <include file="$(find cbf_teleop)/launch/rectifier.launch">
      <arg name="scenario" value="$(arg scenario)"/>
      <arg name="joystick" value="$(arg joystick)"/>
      <arg name="pose_topic" value="$(arg pose_topic)"/>
      <arg name="rviz" value="$(arg rviz)"/>
      <arg name="link_topic" value="$(eval link_topic if crazyflie_driver else '')"/>
      <!-- crazyflie_server answers update_params (an empty list changes nothing) only once its
           connection set-up is done and it forwards cmd_vel; it subscribes to cmd_vel and
           publishes rssi before that. Needs crazyflie_add's enable_parameters (true). -->
      <arg name="link_ready_service"
           value="$(eval 'update_params' if crazyflie_driver else '')"/>
      <arg name="required" value="false"/>
      <arg name="respawn" value="true"/>
      <arg name="roll_trim_deg" value="$(arg roll_trim_deg)"/>
      <arg name="pitch_trim_deg" value="$(arg pitch_trim_deg)"/>
      <arg name="pilot_name" value="$(arg pilot_name)"/>
      <arg name="database" value="$(arg database)"/>
      <arg name="vehicle_name" value="$(arg vehicle_name)"/>
      <arg name="curriculum" value="$(arg curriculum)"/>
      <arg name="rumble" value="$(arg rumble)"/>
    </include>

    <node name="flight_day_check" pkg="cbf_teleop" type="flight_day_check.py" output="screen"
          args="--crazyflie-driver $(arg crazyflie_driver) --joy-package $(arg use_joy_package)
                --cmd-vel /crazyflie/cmd_vel --emergency /crazyflie/emergency
                --pose $(arg pose_topic) --joy /crazyflie/joy" clear_params="true"/>
  </group>
</launch>
