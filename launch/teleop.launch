<?xml version="1.0"?>
<!-- Flight day: a real Crazyflie through crazyflie_ros, a real gamepad through the `joy` driver,
     and a mocap driver publishing geometry_msgs/PoseStamped. None of these packages is in
     Debian; install them in your workspace. The rectifier sits between the gamepad and
     crazyflie_server:
       roslaunch cbf_teleop teleop.launch scenario:=box uri:=radio://0/80/2M
     The joy driver must run with autorepeat_rate >= 20 Hz (it publishes nothing while the sticks
     are still, and the rectifier treats a silent gamepad as lost). -->
<launch>
  <arg name="scenario" default="box"/>
  <arg name="uri" default="radio://0/80/2M"/>
  <arg name="joy_dev" default="/dev/input/js0"/>
  <arg name="joystick" default="xbox360" doc="xbox360 | f310_directinput"/>
  <arg name="pose_topic" default="/vrpn_client_node/crazyflie/pose"
       doc="the mocap driver's PoseStamped topic (vrpn_client_ros, mocap_optitrack, ...)"/>
  <arg name="use_joy_package" default="true"
       doc="false: use this package's joystick_node (Linux joystick API) instead of joy"/>
  <arg name="rviz" default="false"/>
  <arg name="crazyflie_driver" default="true"
       doc="false: start everything but crazyflie_ros (e.g. to check this file without it)"/>

  <include if="$(arg crazyflie_driver)" file="$(find crazyflie_driver)/launch/crazyflie_server.launch"/>

  <group ns="crazyflie">
    <include if="$(arg crazyflie_driver)" file="$(find crazyflie_driver)/launch/crazyflie_add.launch">
      <arg name="uri" value="$(arg uri)"/>
      <arg name="tf_prefix" value="crazyflie"/>
    </include>

    <node if="$(arg use_joy_package)" name="joy" pkg="joy" type="joy_node" output="screen"
          clear_params="true">
      <param name="dev" value="$(arg joy_dev)"/>
      <param name="autorepeat_rate" value="50"/>
    </node>
    <node unless="$(arg use_joy_package)" name="joystick_node" pkg="cbf_teleop"
          type="joystick_node" output="screen" clear_params="true">
      <param name="dev" value="$(arg joy_dev)"/>
      <param name="autorepeat_rate_hz" value="50"/>
    </node>

    <include file="$(find cbf_teleop)/launch/rectifier.launch">
      <arg name="scenario" value="$(arg scenario)"/>
      <arg name="joystick" value="$(arg joystick)"/>
      <arg name="pose_topic" value="$(arg pose_topic)"/>
      <arg name="rviz" value="$(arg rviz)"/>
    </include>
  </group>
</launch>
