<?xml version="1.0"?>
<package format="3">
  <name>cbf_teleop</name>
  <version>0.1.0</version>
  <description>
    Safe gamepad teleoperation of a Crazyflie in a motion-capture room: a supervisory safety
    rectifier that minimally changes the pilot's roll, pitch and thrust with an exponential
    control barrier function QP so the vehicle stays in its safe set (virtual box, tube,
    obstacles), a Crazyflie simulator, scripted pilots, bag replay and the expertise metric.
  </description>
  <maintainer email="cbf-teleop@lists.robotics-lab.org">cbf_teleop maintainers</maintainer>
  <license>BSD-3-Clause</license>

  <buildtool_depend>catkin</buildtool_depend>
  <build_depend>message_generation</build_depend>
  <build_depend>eigen</build_depend>
  <depend>roscpp</depend>
  <depend>rosbag</depend>
  <depend>roslz4</depend>
  <depend>bzip2</depend>
  <depend>std_msgs</depend>
  <depend>std_srvs</depend>
  <depend>sensor_msgs</depend>
  <depend>geometry_msgs</depend>
  <depend>nav_msgs</depend>
  <depend>rosgraph_msgs</depend>
  <depend>visualization_msgs</depend>
  <depend>diagnostic_msgs</depend>
  <depend>diagnostic_updater</depend>
  <depend>tf2</depend>
  <depend>tf2_ros</depend>
  <depend>topic_tools</depend>
  <depend>yaml-cpp</depend>
  <depend>sqlite3</depend>
  <exec_depend>message_runtime</exec_depend>
  <exec_depend>rviz</exec_depend>
  <exec_depend>python3-matplotlib</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <!-- Flight day (teleop.launch): not in Debian; scripts/get_drivers.sh builds them at the
       commits of config/drivers.rosinstall. Run-time only: the build, the tests and the
       simulator do not need them. -->
  <exec_depend>crazyflie_driver</exec_depend>
  <exec_depend>joy</exec_depend>
  <test_depend>rostest</test_depend>
  <test_depend>gtest</test_depend>
  <test_depend>python3-pytest</test_depend>
</package>
