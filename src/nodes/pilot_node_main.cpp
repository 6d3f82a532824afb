// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
// pilot_node: a scripted pilot that publishes `joy` like a gamepad.
#include <ros/ros.h>

#include "cbf_teleop/wrapper/flight/config/ros_params.h"
#include "cbf_teleop/wrapper/sim/config/pilot_node_config.h"
#include "cbf_teleop/wrapper/sim/pilot_node.h"

int main(int argc, char** argv) {
  ros::init(argc, argv, "pilot_node");
  ros::NodeHandle nh;
  ros::NodeHandle pnh("~");
  cbf_teleop::wrapper::PilotNodeConfig config;
  if (!cbf_teleop::wrapper::loadOrReport(pnh, "pilot_node",
                                         cbf_teleop::wrapper::loadPilotNodeConfig, &config)) {
    return 1;
  }
  cbf_teleop::wrapper::PilotNode node(nh, config);
  ros::spin();
  return 0;
}
