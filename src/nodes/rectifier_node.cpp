// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
// rectifier_node: the live safety rectifier. Parameters: see config/*.yaml and
// launch/rectifier.launch; a bad parameter file stops it here with every error listed.
#include <ros/ros.h>

#include "cbf_teleop/wrapper/config.h"
#include "cbf_teleop/wrapper/rectifier_node.h"
#include "cbf_teleop/wrapper/ros_params.h"

int main(int argc, char** argv) {
  ros::init(argc, argv, "rectifier_node");
  ros::NodeHandle nh;
  ros::NodeHandle pnh("~");
  cbf_teleop::wrapper::NodeConfig config;
  std::string yaml;
  if (!cbf_teleop::wrapper::loadOrReport(pnh, "rectifier_node", cbf_teleop::wrapper::loadNodeConfig,
                                         &config, &yaml)) {
    return 1;
  }
  cbf_teleop::wrapper::RectifierNode node(nh, pnh, config, yaml);
  ros::spin();
  return 0;
}
