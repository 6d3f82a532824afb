// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
#include "cbf_teleop/wrapper/sim/config/closed_loop_config.h"

#include <limits>

#include "cbf_teleop/wrapper/flight/config/node_config.h"
#include "cbf_teleop/wrapper/flight/config/yaml_files.h"
#include "cbf_teleop/wrapper/sim/config/pilot_node_config.h"
#include "cbf_teleop/wrapper/sim/config/sim_node_config.h"

namespace cbf_teleop {
namespace wrapper {
std::vector<std::string> loadClosedLoopConfig(const std::string& config_dir,
                                              const std::string& scenario, PilotProfile profile,
                                              std::uint64_t seed, ClosedLoopConfig* out) {
  YAML::Node rectifier_tree, sim_tree, pilot_tree;
  std::vector<std::string> errors =
      mergeYamlFiles(config_dir, rectifierNodeFiles(scenario), &rectifier_tree);
  if (errors.empty()) errors = mergeYamlFiles(config_dir, simNodeFiles(scenario), &sim_tree);
  if (errors.empty()) errors = mergeYamlFiles(config_dir, pilotNodeFiles(scenario), &pilot_tree);
  if (!errors.empty()) return errors;
  // The pilot's parameters, which sim.launch sets.
  // A script pilot's script is the caller's: load it as bang_bang (no script needed).
  pilot_tree["pilot"]["profile"] =
      toString(usesScript(profile) ? PilotProfile::kBangBang : profile);
  pilot_tree["pilot"]["seed"] = static_cast<long long>(seed);
  sim_tree["sim"]["seed"] = static_cast<long long>(seed);  // sim.launch's seed:= seeds both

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
