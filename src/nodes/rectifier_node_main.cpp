// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
// rectifier_node: the live safety rectifier. Parameters: see config/*.yaml and
// launch/rectifier.launch; a bad parameter file stops it here with every error listed.
//
// The way out sends zero thrust first (RectifierNode::publishZeroOnExit()): SIGINT (Ctrl-C,
// roslaunch stop), SIGTERM and the master's `shutdown` call (rosnode kill, a second node of the
// same name) only ask the main loop to stop; roscpp's own handlers would end the node at once.
#include <ros/ros.h>
#include <ros/xmlrpc_manager.h>

#include <chrono>
#include <csignal>
#include <thread>

#include "cbf_teleop/wrapper/flight/config/launched_parameters.h"
#include "cbf_teleop/wrapper/flight/config/node_config.h"
#include "cbf_teleop/wrapper/flight/config/ros_params.h"
#include "cbf_teleop/wrapper/flight/rectifier_node.h"

namespace {

volatile std::sig_atomic_t g_stop = 0;

void onSignal(int /*signal*/) { g_stop = 1; }

// The master's shutdown request, answered as roscpp answers it, without shutting down yet.
void onShutdownRequest(XmlRpc::XmlRpcValue& params, XmlRpc::XmlRpcValue& result) {
  if (params.getType() == XmlRpc::XmlRpcValue::TypeArray && params.size() > 1) {
    ROS_WARN("rectifier_node: shutdown requested: %s", static_cast<std::string>(params[1]).c_str());
  }
  g_stop = 1;
  result = ros::xmlrpc::responseInt(1, "", 0);
}

}  // namespace

int main(int argc, char** argv) {
  ros::init(argc, argv, "rectifier_node", ros::init_options::NoSigintHandler);
  std::signal(SIGINT, onSignal);
  std::signal(SIGTERM, onSignal);
  ros::NodeHandle nh;
  ros::NodeHandle pnh("~");
  ros::XMLRPCManager::instance()->unbind("shutdown");
  ros::XMLRPCManager::instance()->bind("shutdown", onShutdownRequest);
  // The parameters as the launch loaded them: stored at the first start, compared on a respawn.
  YAML::Node tree = cbf_teleop::wrapper::parametersAsYaml(pnh);
  const cbf_teleop::wrapper::LaunchedParameters launched =
      cbf_teleop::wrapper::compareWithLaunched(&tree);
  cbf_teleop::wrapper::NodeConfig config;
  std::string yaml;
  if (!cbf_teleop::wrapper::loadOrReport(tree, pnh.getNamespace(), "rectifier_node",
                                         cbf_teleop::wrapper::loadNodeConfig, &config, &yaml)) {
    return 1;
  }
  if (!launched.respawned) pnh.setParam(cbf_teleop::wrapper::kLaunchedParametersKey, yaml);
  cbf_teleop::wrapper::RectifierNode node(nh, pnh, config, yaml, launched.changed);
  // One spinner thread: the callbacks stay serialised as under ros::spin().
  ros::AsyncSpinner spinner(1);
  spinner.start();
  while (!g_stop && ros::ok()) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  spinner.stop();  // waits for a running callback: no step publishes after this
  node.publishZeroOnExit();
  ros::shutdown();
  return 0;
}
