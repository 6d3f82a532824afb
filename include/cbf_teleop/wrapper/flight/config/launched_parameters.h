// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
#pragma once

#include <yaml-cpp/yaml.h>

#include <string>
#include <vector>

#include "cbf_teleop/wrapper/flight/config/yaml_diff.h"

namespace cbf_teleop {
namespace wrapper {

/// The key, under rectifier_node's private namespace, of its parameters as it found them at its
/// first start after the launch (YAML text). roslaunch clears a node's private namespace
/// (clear_params="true", as every launch file here sets) when it launches it, but not when it
/// respawns it: finding the key at start-up means the node was respawned, and whatever differs
/// from it was changed on the parameter server in the meantime (`rosparam set`).
constexpr const char* kLaunchedParametersKey = "launched_parameters";

/// What the node's parameters are, compared with those the launch loaded.
struct LaunchedParameters {
  bool respawned = false;  ///< kLaunchedParametersKey was there.
  /// Where the parameters now differ from the launched ones (a = as launched, b = now); an
  /// unreadable stored copy is one difference at kLaunchedParametersKey.
  std::vector<YamlDifference> changed;
};

/// Takes kLaunchedParametersKey out of `tree` (the node's private parameters, so that the
/// loader and ~config see only the configuration) and compares the rest with it.
LaunchedParameters compareWithLaunched(YAML::Node* tree);

/// "key: as launched A, now B", for the log.
std::string describe(const YamlDifference& difference);

}  // namespace wrapper
}  // namespace cbf_teleop
