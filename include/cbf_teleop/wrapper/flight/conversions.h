// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
#pragma once

#include <geometry_msgs/PoseStamped.h>
#include <geometry_msgs/Twist.h>
#include <geometry_msgs/Vector3.h>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "cbf_teleop/core/command.h"

namespace cbf_teleop {
namespace wrapper {

/// CrazyflieCommand (SI, REP-103) → cmd_vel as crazyflie_ros' crazyflie_server reads it:
/// linear.x = pitch [deg], linear.y = roll [deg], angular.z = −yaw rate [deg/s] (clockwise
/// positive), linear.z = thrust [PWM]. Every other field is zero.
geometry_msgs::Twist toTwist(const CrazyflieCommand& command);

/// Roll and pitch trims [deg], added to cmd_vel's linear.y and linear.x exactly as crazyflie_server
/// adds crazyflie_add's roll_trim and pitch_trim. teleop.launch keeps the driver's at 0 and gives
/// them to the rectifier (node.roll_trim_deg, node.pitch_trim_deg), which adds them at this
/// boundary and records them in ~config, so replay and status know what the vehicle was sent.
struct CmdVelTrim {
  double roll_deg = 0.0;
  double pitch_deg = 0.0;
};

/// toTwist() plus the trims, for commands with thrust > 0 only: a zero-thrust command (DISARMED,
/// EMERGENCY, the end of a descent) stays all zeros.
geometry_msgs::Twist toTwist(const CrazyflieCommand& command, const CmdVelTrim& trim);

/// The inverse of toTwist() (for the simulator and the replay tool).
CrazyflieCommand fromTwist(const geometry_msgs::Twist& twist);

/// A pose message's position [m] and orientation (world ← body).
inline Eigen::Vector3d toEigen(const geometry_msgs::Point& p) { return {p.x, p.y, p.z}; }
inline Eigen::Quaterniond toEigen(const geometry_msgs::Quaternion& q) {
  return Eigen::Quaterniond(q.w, q.x, q.y, q.z);
}

/// The other way: a position [m] or a vector as message fields, and an orientation.
template <typename XyzMessage>
XyzMessage toXyzMessage(const Eigen::Vector3d& v) {
  XyzMessage m;
  m.x = v.x();
  m.y = v.y();
  m.z = v.z();
  return m;
}
inline geometry_msgs::Point toPoint(const Eigen::Vector3d& v) {
  return toXyzMessage<geometry_msgs::Point>(v);
}
inline geometry_msgs::Vector3 toVector3(const Eigen::Vector3d& v) {
  return toXyzMessage<geometry_msgs::Vector3>(v);
}
inline geometry_msgs::Quaternion toQuaternion(const Eigen::Quaterniond& q) {
  geometry_msgs::Quaternion m;
  m.w = q.w();
  m.x = q.x();
  m.y = q.y();
  m.z = q.z();
  return m;
}

}  // namespace wrapper
}  // namespace cbf_teleop
