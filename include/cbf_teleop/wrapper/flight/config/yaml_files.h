// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
#pragma once

#include <yaml-cpp/yaml.h>

#include <string>
#include <vector>

namespace cbf_teleop {
namespace wrapper {

/// Reads a YAML file into *out; false (and a message in *error) if it cannot be read or parsed.
bool loadYamlFile(const std::string& path, YAML::Node* out, std::string* error);

/// Merges maps recursively (keys of `overlay` win), as rosparam does for several files.
YAML::Node mergeYaml(const YAML::Node& base, const YAML::Node& overlay);

/// Reads `files` (paths relative to `dir`) and merges them in order into *out, as rosparam loads
/// them one after the other; returns the message of the first that cannot be read (nothing else
/// is merged then), or an empty list.
std::vector<std::string> mergeYamlFiles(const std::string& dir,
                                        const std::vector<std::string>& files, YAML::Node* out);

/// The package's parameter files each node loads, relative to its config/ directory, in the order
/// the launch files load them (launch/rectifier.launch, launch/sim.launch; test_shipped_files
/// checks that they agree): `scenario` names a file of config/scenarios/, `joystick` one of
/// config/joystick/.
std::vector<std::string> rectifierNodeFiles(const std::string& scenario,
                                            const std::string& joystick = "xbox360");
std::vector<std::string> simNodeFiles(const std::string& scenario);
std::vector<std::string> pilotNodeFiles(const std::string& scenario,
                                        const std::string& joystick = "xbox360");

}  // namespace wrapper
}  // namespace cbf_teleop
