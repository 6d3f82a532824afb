// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
// quadrotor_sim_node: a simulated Crazyflie behind crazyflie_ros' cmd_vel interface, with mocap.
#include <ros/ros.h>

#include "cbf_teleop/wrapper/flight/config/ros_params.h"
#include "cbf_teleop/wrapper/sim/config/sim_node_config.h"
#include "cbf_teleop/wrapper/sim/sim_node.h"

int main(int argc, char** argv) {
  ros::init(argc, argv, "quadrotor_sim_node");
  ros::NodeHandle nh;
  ros::NodeHandle pnh("~");
  cbf_teleop::wrapper::SimNodeConfig config;
  if (!cbf_teleop::wrapper::loadOrReport(pnh, "quadrotor_sim_node",
                                         cbf_teleop::wrapper::loadSimNodeConfig, &config)) {
    return 1;
  }
  cbf_teleop::wrapper::SimNode node(nh, pnh, config);
  node.spin();
  return 0;
}
