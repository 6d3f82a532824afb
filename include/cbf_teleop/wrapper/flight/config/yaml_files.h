// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
#pragma once

#include <yaml-cpp/yaml.h>

#include <string>

namespace cbf_teleop {
namespace wrapper {

/// Reads a YAML file into *out; false (and a message in *error) if it cannot be read or parsed.
bool loadYamlFile(const std::string& path, YAML::Node* out, std::string* error);

/// Merges maps recursively (keys of `overlay` win), as rosparam does for several files.
YAML::Node mergeYaml(const YAML::Node& base, const YAML::Node& overlay);

}  // namespace wrapper
}  // namespace cbf_teleop
