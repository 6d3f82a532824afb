// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
#pragma once

#include <cbf_teleop/RectifierStatus.h>
#include <nav_msgs/Odometry.h>
#include <ros/ros.h>

#include "cbf_teleop/sim/pilot.h"
#include "cbf_teleop/wrapper/sim/config/pilot_node_config.h"

namespace cbf_teleop {
namespace wrapper {

/// A scripted pilot that publishes sensor_msgs/Joy on `joy` like a gamepad (axes in [−1, 1] at
/// the pilot's rate, quantised), looking at the vehicle through `ground_truth`
/// (nav_msgs/Odometry) as a person in the room would.
///
/// Like a person at the ground station, it holds the gamepad at rest (sticks centred, thrust
/// down, no button) until `rectifier_status` (cbf_teleop/RectifierStatus) says the rectifier is
/// ready to arm: DISARMED, with a pose and this gamepad's messages. Its script (the first arm
/// press 1 s in) starts then, so a rectifier that comes up late cannot miss the arm presses.
class PilotNode {
 public:
  PilotNode(ros::NodeHandle nh, const PilotNodeConfig& config);

 private:
  void truthCallback(const nav_msgs::Odometry::ConstPtr& msg);
  void statusCallback(const cbf_teleop::RectifierStatus::ConstPtr& msg);
  void timerCallback(const ros::TimerEvent& event);
  void publish(const CrazyflieCommand& command, bool arm, bool disarm, bool emergency,
               const ros::Time& stamp);

  PilotNodeConfig config_;
  ros::NodeHandle nh_;
  ros::Subscriber truth_sub_;
  ros::Subscriber status_sub_;
  ros::Publisher joy_pub_;
  ros::Timer timer_;
  Pilot pilot_;
  PilotObservation seen_;
  bool has_seen_ = false;
  bool rectifier_ready_ = false;  ///< Latched at the first ready status.
  ros::Time origin_;              ///< The script's t = 0: the first tick after the ready status.
  PilotPhase last_phase_ = PilotPhase::kIdle;
};

}  // namespace wrapper
}  // namespace cbf_teleop
