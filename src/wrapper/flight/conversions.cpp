// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
#include "cbf_teleop/wrapper/flight/conversions.h"

#include <cmath>

#include "cbf_teleop/core/angles.h"

namespace cbf_teleop {
namespace wrapper {

geometry_msgs::Twist toTwist(const CrazyflieCommand& command) {
  geometry_msgs::Twist twist;
  twist.linear.x = command.pitch_rad * kRadToDeg;
  twist.linear.y = command.roll_rad * kRadToDeg;
  twist.linear.z = command.thrust_pwm;
  // crazyflie_ros counts yaw rate clockwise positive (seen from above), REP-103 the other way.
  twist.angular.z = 0.0 - command.yaw_rate_radps * kRadToDeg;  // 0.0 - x: no "-0" for zero
  return twist;
}

geometry_msgs::Twist toTwist(const CrazyflieCommand& command, const CmdVelTrim& trim) {
  geometry_msgs::Twist twist = toTwist(command);
  if (command.thrust_pwm > 0.0) {
    twist.linear.y += trim.roll_deg;
    twist.linear.x += trim.pitch_deg;
  }
  return twist;
}

CrazyflieCommand fromTwist(const geometry_msgs::Twist& twist) {
  CrazyflieCommand command;
  command.pitch_rad = twist.linear.x / kRadToDeg;
  command.roll_rad = twist.linear.y / kRadToDeg;
  command.thrust_pwm = twist.linear.z;
  command.yaw_rate_radps = -twist.angular.z / kRadToDeg;
  return command;
}

}  // namespace wrapper
}  // namespace cbf_teleop
