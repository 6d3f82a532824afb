<?xml version="1.0"?>
<!-- crazyflie_ros' crazyflie_add with the settings teleop.launch flies with: adds the vehicle at
     `uri` to a running crazyflie_server as /crazyflie (its topics /crazyflie/cmd_vel,
     /crazyflie/rssi, its services /crazyflie/emergency, /crazyflie/update_params). teleop.launch
     includes it; run it by hand to add a vehicle that was switched on after teleop.launch:
       roslaunch cbf_teleop crazyflie_add.launch uri:=radio://0/80/2M
     (crazyflie_driver's own crazyflie_add.launch has other logging defaults). The driver's trims
     stay 0: crazyflie_server would add them after the rectifier, which would not know;
     teleop.launch's roll_trim_deg / pitch_trim_deg go to the rectifier instead. -->
<launch>
  <arg name="uri" default="radio://0/80/2M"/>
  <node pkg="crazyflie_driver" type="crazyflie_add" name="crazyflie_add" output="screen"
        clear_params="true">
    <param name="uri" value="$(arg uri)"/>
    <param name="tf_prefix" value="crazyflie"/>
    <param name="roll_trim" value="0"/>
    <param name="pitch_trim" value="0"/>
    <!-- rssi on every radio ack: teleop.launch's link_topic -->
    <param name="enable_logging" value="true"/>
    <!-- update_params: teleop.launch's link_ready_service -->
    <param name="enable_parameters" value="true"/>
    <param name="use_ros_time" value="true"/>
    <param name="enable_logging_imu" value="false"/>
    <param name="enable_logging_temperature" value="false"/>
    <param name="enable_logging_magnetic_field" value="false"/>
    <param name="enable_logging_pressure" value="false"/>
    <param name="enable_logging_battery" value="true"/>
    <param name="enable_logging_pose" value="false"/>
    <param name="enable_logging_packets" value="false"/>
  </node>
</launch>
