// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
#pragma once

#include <yaml-cpp/yaml.h>

#include <string>

#include "cbf_teleop/wrapper/flight/config/yaml_files.h"

namespace cbf_teleop {
namespace wrapper {

/// The parameter tree rectifier.launch loads from the shipped files (vehicle, rectifier, the
/// xbox360 mapping, config/scenarios/<scenario>.yaml), merged as rosparam does. Wrapper tests
/// only (CBF_TELEOP_SOURCE_DIR: the package's directory).
inline YAML::Node shippedNodeTree(const std::string& scenario = "box") {
  YAML::Node tree;
  mergeYamlFiles(std::string(CBF_TELEOP_SOURCE_DIR) + "/config", rectifierNodeFiles(scenario),
                 &tree);
  return tree;
}

}  // namespace wrapper
}  // namespace cbf_teleop
