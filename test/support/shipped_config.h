// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
#pragma once

#include <yaml-cpp/yaml.h>

#include <string>

#include "cbf_teleop/wrapper/flight/config.h"

namespace cbf_teleop {
namespace wrapper {

/// The parameter tree rectifier.launch loads from the shipped files (vehicle, rectifier, the
/// xbox360 mapping, config/scenarios/<scenario>.yaml), merged as rosparam does. Wrapper tests
/// only (CBF_TELEOP_SOURCE_DIR: the package's directory).
inline YAML::Node shippedNodeTree(const std::string& scenario = "box") {
  const std::string dir = std::string(CBF_TELEOP_SOURCE_DIR) + "/config/";
  YAML::Node tree = YAML::LoadFile(dir + "crazyflie2.yaml");
  for (const std::string& f : {std::string("rectifier.yaml"), std::string("joystick/xbox360.yaml"),
                               "scenarios/" + scenario + ".yaml"}) {
    tree = mergeYaml(tree, YAML::LoadFile(dir + f));
  }
  return tree;
}

}  // namespace wrapper
}  // namespace cbf_teleop
