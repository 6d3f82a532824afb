// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
#include "cbf_teleop/wrapper/sim/config/closed_loop_config.h"

#include <limits>

#include "cbf_teleop/wrapper/flight/config/node_config.h"
#include "cbf_teleop/wrapper/flight/config/yaml_files.h"
#include "cbf_teleop/wrapper/sim/config/pilot_node_config.h"
#include "cbf_teleop/wrapper/sim/config/sim_node_config.h"

namespace cbf_teleop {
namespace wrapper {
namespace {

/// Merges the files in order into *merged; false (with the error appended) if one is unreadable.
bool mergeFiles(const std::string& dir, const std::vector<std::string>& files, YAML::Node* merged,
                std::vector<std::string>* errors) {
  *merged = YAML::Node(YAML::NodeType::Map);
  for (const std::string& f : files) {
    YAML::Node node;
    std::string why;
    if (!loadYamlFile(dir + "/" + f, &node, &why)) {
      errors->push_back(dir + "/" + f + ": " + why);
      return false;
    }
    *merged = mergeYaml(*merged, node);
  }
  return true;
}

}  // namespace

std::vector<std::string> loadClosedLoopConfig(const std::string& config_dir,
                                              const std::string& scenario, PilotProfile profile,
                                              std::uint64_t seed, ClosedLoopConfig* out) {
  std::vector<std::string> errors;
  const std::string scenario_file = "scenarios/" + scenario + ".yaml";
  YAML::Node rectifier_tree, sim_tree, pilot_tree;
  if (!mergeFiles(config_dir,
                  {"crazyflie2.yaml", "rectifier.yaml", "joystick/xbox360.yaml", scenario_file},
                  &rectifier_tree, &errors) ||
      !mergeFiles(config_dir, {"sim.yaml", scenario_file}, &sim_tree, &errors) ||
      !mergeFiles(config_dir, {"crazyflie2.yaml", "joystick/xbox360.yaml", scenario_file},
                  &pilot_tree, &errors)) {
    return errors;
  }
  // sim.launch's start points and the pilot's parameters.
  const Eigen::Vector3d start = scenario == "box"    ? Eigen::Vector3d(0.0, 0.0, 0.0)
                                : scenario == "tube" ? Eigen::Vector3d(0.7, 0.0, 0.0)
                                                     : Eigen::Vector3d(0.73, 0.0, 0.0);
  for (int i = 0; i < 3; ++i) sim_tree["start_m"].push_back(start[i]);
  sim_tree["start_yaw_deg"] = 0.0;
  // A script pilot's script is the caller's: load it as bang_bang (no script needed).
  pilot_tree["pilot"]["profile"] =
      toString(profile == PilotProfile::kScript ? PilotProfile::kBangBang : profile);
  pilot_tree["pilot"]["seed"] = static_cast<long long>(seed);

  NodeConfig node;
  SimNodeConfig sim;
  PilotNodeConfig pilot;
  appendPrefixed("rectifier_node: ", loadNodeConfig(rectifier_tree, &node), &errors);
  appendPrefixed("quadrotor_sim_node: ", loadSimNodeConfig(sim_tree, &sim), &errors);
  appendPrefixed("pilot_node: ", loadPilotNodeConfig(pilot_tree, &pilot), &errors);
  if (!errors.empty()) return errors;

  ClosedLoopConfig c;
  c.sim = sim.sim;
  c.rectifier = node.rectifier.rectifier;
  c.barriers = node.rectifier.barriers;
  c.estimator = node.rectifier.estimator;
  c.latency_compensation_s = node.rectifier.latency_compensation_s;
  c.supervisor = node.supervisor;
  c.joystick = node.joystick;
  c.pilot = pilot.pilot;
  c.pilot.profile = profile;
  c.pilot.duration_s = std::numeric_limits<double>::infinity();
  c.control_rate_hz = node.rate_hz;
  c.duration_s = 60.0;
  c.start_m = sim.start_m;
  c.start_yaw_rad = sim.start_yaw_rad;
  if (out != nullptr) *out = std::move(c);
  return errors;
}

}  // namespace wrapper
}  // namespace cbf_teleop
