// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
#include "cbf_teleop/wrapper/sim/pilot_node.h"

#include <sensor_msgs/Joy.h>

#include "cbf_teleop/wrapper/flight/conversions.h"

namespace cbf_teleop {
namespace wrapper {

PilotNode::PilotNode(ros::NodeHandle nh, const PilotNodeConfig& config)
    : config_(config), nh_(nh), pilot_(config.pilot) {
  truth_sub_ = nh_.subscribe("ground_truth", 1, &PilotNode::truthCallback, this);
  status_sub_ = nh_.subscribe("rectifier_status", 10, &PilotNode::statusCallback, this);
  joy_pub_ = nh_.advertise<sensor_msgs::Joy>("joy", 1);
  timer_ =
      nh_.createTimer(ros::Duration(1.0 / config_.pilot.rate_hz), &PilotNode::timerCallback, this);
  ROS_INFO("pilot_node: %s pilot, seed %llu, %.0f Hz gamepad", toString(config_.pilot.profile),
           static_cast<unsigned long long>(config_.pilot.seed), config_.pilot.rate_hz);
}

void PilotNode::truthCallback(const nav_msgs::Odometry::ConstPtr& msg) {
  const Eigen::Quaterniond q = toEigen(msg->pose.pose.orientation);
  const Eigen::Vector3d v_body(msg->twist.twist.linear.x, msg->twist.twist.linear.y,
                               msg->twist.twist.linear.z);
  seen_ = observeVehicle(toEigen(msg->pose.pose.position), q * v_body, q);
  has_seen_ = true;
}

void PilotNode::statusCallback(const cbf_teleop::RectifierStatus::ConstPtr& msg) {
  if (rectifier_ready_) return;
  if (msg->mode == cbf_teleop::RectifierStatus::MODE_DISARMED && msg->estimator_initialized &&
      msg->joy_received > 0) {
    rectifier_ready_ = true;
    ROS_INFO("pilot_node: the rectifier is ready to arm; starting the script");
  }
}

void PilotNode::timerCallback(const ros::TimerEvent&) {
  if (!has_seen_) return;  // the pilot waits until the vehicle is on the mocap
  const ros::Time now = ros::Time::now();
  if (!rectifier_ready_) {
    ROS_INFO_ONCE(
        "pilot_node: gamepad at rest until rectifier_status says DISARMED with a pose "
        "and this gamepad");
    publish(CrazyflieCommand{}, false, false, false, now);
    return;
  }
  if (origin_.isZero()) origin_ = now;
  const PilotOutput out = pilot_.update((now - origin_).toSec(), seen_);
  if (out.phase != last_phase_) {
    ROS_INFO("pilot_node: %s", toString(out.phase));
    last_phase_ = out.phase;
  }
  publish(out.command, out.arm, out.disarm, out.emergency, now);
}

void PilotNode::publish(const CrazyflieCommand& command, bool arm, bool disarm, bool emergency,
                        const ros::Time& stamp) {
  sensor_msgs::Joy joy;
  joy.header.stamp = stamp;
  joy.axes.assign(config_.joystick.requiredAxes(), 0.0f);
  joy.buttons.assign(config_.joystick.requiredButtons(), 0);
  encodeJoystick(config_.joystick, command, arm, disarm, emergency, joy.axes.data(),
                 static_cast<int>(joy.axes.size()), joy.buttons.data(),
                 static_cast<int>(joy.buttons.size()));
  joy_pub_.publish(joy);
}

}  // namespace wrapper
}  // namespace cbf_teleop
