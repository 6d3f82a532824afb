// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
// A mocap pose as a geometry_msgs/PoseStamped, for the wrapper tests that write bags or feed the
// node (ROS message types: include it from ROS tests only).
#pragma once

#include <geometry_msgs/PoseStamped.h>
#include <ros/time.h>

#include <Eigen/Geometry>

namespace cbf_teleop {
namespace test {

/// `position_m` and `orientation` (world ENU) stamped `stamp`, in frame "world", as
/// vrpn_client_ros publishes them.
inline geometry_msgs::PoseStamped mocapPoseMsg(const ros::Time& stamp,
                                               const Eigen::Vector3d& position_m,
                                               const Eigen::Quaterniond& orientation) {
  geometry_msgs::PoseStamped msg;
  msg.header.stamp = stamp;
  msg.header.frame_id = "world";
  msg.pose.position.x = position_m.x();
  msg.pose.position.y = position_m.y();
  msg.pose.position.z = position_m.z();
  msg.pose.orientation.w = orientation.w();
  msg.pose.orientation.x = orientation.x();
  msg.pose.orientation.y = orientation.y();
  msg.pose.orientation.z = orientation.z();
  return msg;
}

}  // namespace test
}  // namespace cbf_teleop
