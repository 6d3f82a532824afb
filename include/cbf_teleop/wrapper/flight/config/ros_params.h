// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
#pragma once

#include <ros/ros.h>
#include <yaml-cpp/yaml.h>

#include <string>

namespace cbf_teleop {
namespace wrapper {

/// The parameter tree under `nh`'s namespace as YAML (maps, lists and scalars; what rosparam
/// loaded from the config files), so one loader serves the node and the offline tools.
YAML::Node parametersAsYaml(const ros::NodeHandle& nh);

/// Loads a node's configuration with `load` (a loader taking the tree, `out` and a KeyLog) from
/// the parameter tree `tree` of namespace `ns`;
/// on error prints every problem (one line each, naming the key and the rule) and returns false.
/// The caller exits non-zero then. `yaml_text`, if given, gets the tree as YAML.
template <typename Config, typename Loader>
bool loadOrReport(const YAML::Node& tree, const std::string& ns, const char* node_name, Loader load,
                  Config* out, std::string* yaml_text = nullptr) {
  const std::vector<std::string> errors = load(tree, out, nullptr);
  if (!errors.empty()) {
    ROS_FATAL("%s: %zu bad parameter(s) under %s:", node_name, errors.size(), ns.c_str());
    for (const std::string& e : errors) ROS_FATAL("  %s/%s", ns.c_str(), e.c_str());
    return false;
  }
  if (yaml_text != nullptr) {
    YAML::Emitter emitter;
    emitter << tree;
    *yaml_text = emitter.c_str();
  }
  return true;
}

/// The same from the node's private parameters.
template <typename Config, typename Loader>
bool loadOrReport(const ros::NodeHandle& pnh, const char* node_name, Loader load, Config* out,
                  std::string* yaml_text = nullptr) {
  return loadOrReport(parametersAsYaml(pnh), pnh.getNamespace(), node_name, load, out, yaml_text);
}

}  // namespace wrapper
}  // namespace cbf_teleop
