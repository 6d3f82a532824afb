// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
// doc/parameters.md cannot drift from the loaders: GIVEN the parameter trees of the shipped
// files (and one that takes every optional branch: each constraint type, scenario poles, a stick
// script) WHEN every node's loader reads them with a KeyLog THEN each node's table in
// doc/parameters.md lists exactly the keys that node reads and no node before it does, each with
// a unit that matches its name's suffix, a range, and "required" or the loader's own default.
// Every failure names the key and says what to change in doc/parameters.md.
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <fstream>
#include <map>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "cbf_teleop/wrapper/flight/config/joystick_node_config.h"
#include "cbf_teleop/wrapper/flight/config/node_config.h"
#include "cbf_teleop/wrapper/flight/config/yaml_files.h"
#include "cbf_teleop/wrapper/sim/config/pilot_node_config.h"
#include "cbf_teleop/wrapper/sim/config/sim_node_config.h"

namespace cbf_teleop {
namespace wrapper {
namespace {

const std::string kSource = CBF_TELEOP_SOURCE_DIR;
const std::string kConfigDir = kSource + "/config";

YAML::Node filesTree(const std::vector<std::string>& files) {
  YAML::Node tree;
  const std::vector<std::string> errors = mergeYamlFiles(kConfigDir, files, &tree);
  EXPECT_TRUE(errors.empty()) << errors.front();
  return tree;
}

/// The shipped box plus one constraint of every type and the scenario's own poles.
YAML::Node everyScenarioKey(YAML::Node tree) {
  tree["scenario"] = YAML::Load(R"(
name: everything
sim_start_m: [0.0, 0.0, 0.0]
poles: {horizontal_per_s: [1.5, 1.5], vertical_per_s: [8.0, 8.0]}
constraints:
  - {type: box, name: box, min_m: [-1, -1, 0.6], max_m: [1, 1, 1.0]}
  - {type: tube, name: tube, center_xy_m: [0, 0], inner_radius_m: 0.1, outer_radius_m: 0.9,
     z_min_m: 0.5, z_max_m: 1.1}
  - {type: super_ellipsoid, name: obstacle, center_m: [0.5, 0, 0.4],
     half_extents_m: [0.05, 0.05, 0.1], exponent_r: 4, exponent_n: 4, clearance_m: 0.05}
  - {type: half_space, name: wall, normal: [1, 0, 0], offset_m: -1.5}
  - {type: sphere, name: lamp, center_m: [0, 0, 2], radius_m: 0.3, keep_out: true}
  - {type: speed_limit, name: speed_limit, max_horizontal_speed_mps: 1.0, rate_per_s: 2.0}
)");
  return tree;
}

/// What each node's loader reads, by key, in the table's order of nodes.
std::vector<std::pair<std::string, std::map<std::string, ReadKey>>> keysReadByEachNode() {
  auto index = [](const KeyLog& log) {
    std::map<std::string, ReadKey> keys;
    for (const ReadKey& k : log) keys.emplace(k.key, k);
    return keys;
  };
  KeyLog rectifier, sim, pilot, joystick;
  EXPECT_TRUE(loadNodeConfig(filesTree(rectifierNodeFiles("box")), nullptr, &rectifier).empty());
  loadNodeConfig(everyScenarioKey(filesTree(rectifierNodeFiles("box"))), nullptr, &rectifier);
  EXPECT_TRUE(loadSimNodeConfig(filesTree(simNodeFiles("box")), nullptr, &sim).empty());
  YAML::Node pilot_tree = filesTree(pilotNodeFiles("box"));
  pilot_tree["pilot"] = YAML::Load(
      "{profile: script, seed: 1, script: [{duration_s: 1, roll: 0, pitch: 0, yaw: 0, thrust: "
      "0}]}");
  EXPECT_TRUE(loadPilotNodeConfig(pilot_tree, nullptr, &pilot).empty());
  EXPECT_TRUE(loadJoystickNodeConfig(YAML::Node(YAML::NodeType::Map), nullptr, &joystick).empty());
  return {{"rectifier_node", index(rectifier)},
          {"quadrotor_sim_node", index(sim)},
          {"pilot_node", index(pilot)},
          {"joystick_node", index(joystick)}};
}

struct Row {
  std::string key, unit, range, default_value;
};

std::string trimmed(std::string s) {
  const auto first = s.find_first_not_of(" `");
  const auto last = s.find_last_not_of(" `");
  return first == std::string::npos ? "" : s.substr(first, last - first + 1);
}

const std::string kTableFile = "doc/parameters.md";

/// The rows of the table under each "## <node>" of doc/parameters.md, by node and key.
std::map<std::string, std::map<std::string, Row>> tables() {
  std::ifstream in(kSource + "/" + kTableFile);
  EXPECT_TRUE(in.good()) << "cannot read " << kTableFile;
  std::map<std::string, std::map<std::string, Row>> out;
  std::string line, node;
  while (std::getline(in, line)) {
    if (line.rfind("## ", 0) == 0) node = line.substr(3);
    if (node.empty() || line.rfind("| `", 0) != 0) continue;
    std::vector<std::string> cells;
    std::string cell;
    for (std::size_t i = 1; i < line.size(); ++i) {
      if (line[i] == '|') {
        cells.push_back(trimmed(cell));
        cell.clear();
      } else {
        cell += line[i];
      }
    }
    cells.resize(4);
    out[node][cells[0]] = Row{cells[0], cells[1], cells[2], cells[3]};
  }
  return out;
}

/// The unit a key's suffix names ("" for a key without one).
std::string unitOfSuffix(const std::string& key) {
  static const std::vector<std::pair<std::string, std::string>> kSuffixes = {
      {"_n_per_pwm2", "N/PWM²"},
      {"_n_per_pwm", "N/PWM"},
      {"_pwm_per_s", "PWM/s"},
      {"_per_s2", "1/s²"},
      {"_per_s", "1/s"},
      {"_mps2", "m/s²"},
      {"_mps", "m/s"},
      {"_dps", "deg/s"},
      {"_deg", "deg"},
      {"_rad", "rad"},
      {"_hz", "Hz"},
      {"_kg", "kg"},
      {"_m", "m"},
      {"_s", "s"},
      {"_n", "N"},
      {"_pwm", "PWM"}};
  // eq. (19)'s exponent n, not newtons.
  if (key.size() >= 10 && key.compare(key.size() - 10, 10, "exponent_n") == 0) return "";
  for (const auto& [suffix, unit] : kSuffixes) {
    if (key.size() > suffix.size() &&
        key.compare(key.size() - suffix.size(), suffix.size(), suffix) == 0) {
      return unit;
    }
  }
  return "";
}

TEST(ParameterTable, EveryKeyTheLoadersReadIsListedOnceAndNothingElse) {
  const auto read = keysReadByEachNode();
  auto table = tables();
  std::set<std::string> listed_before;
  for (const auto& [node, keys] : read) {
    SCOPED_TRACE(kTableFile + ", ## " + node);
    ASSERT_TRUE(table.count(node)) << "no table for " << node << " (a '## " << node
                                   << "' heading with a | key | unit | range | default | "
                                      "meaning | table under it)";
    const std::map<std::string, Row>& rows = table[node];
    for (const auto& [key, k] : keys) {
      if (listed_before.count(key) || rows.count(key)) continue;
      ADD_FAILURE() << "`" << key << "` is read by " << node
                    << "'s loader but missing: add a row | `" << key
                    << "` | unit | range | default | meaning |";
    }
    for (const auto& [key, row] : rows) {
      if (!keys.count(key)) {
        ADD_FAILURE() << "`" << key << "` is in the table but " << node
                      << "'s loader does not read it: remove the row, or move it to the node "
                         "that reads it";
      } else if (listed_before.count(key)) {
        ADD_FAILURE() << "`" << key
                      << "` is listed again: it belongs only to the first node "
                         "that reads it";
      }
    }
    for (const auto& [key, row] : rows) {
      const auto k = keys.find(key);
      if (k == keys.end()) continue;
      const std::string unit = unitOfSuffix(key);
      if (!unit.empty() && row.unit != unit) {
        ADD_FAILURE() << "`" << key << "`: the unit column says '" << row.unit
                      << "', its name says " << unit;
      }
      if (row.unit.empty()) ADD_FAILURE() << "`" << key << "`: no unit (— for none)";
      if (row.range.empty()) ADD_FAILURE() << "`" << key << "`: no range";
      const bool says_required = row.default_value.rfind("required", 0) == 0;
      if (k->second.required && !says_required) {
        ADD_FAILURE() << "`" << key << "` is required (no default in the loader), the table says '"
                      << row.default_value << "'";
      } else if (!k->second.required &&
                 !(row.default_value == k->second.default_value ||
                   row.default_value.rfind(k->second.default_value + " ", 0) == 0)) {
        ADD_FAILURE() << "`" << key << "`: the loader's default is " << k->second.default_value
                      << ", the table says '" << row.default_value << "'";
      }
    }
    for (const auto& [key, k] : keys) listed_before.insert(key);
    table.erase(node);
  }
  for (const auto& [node, rows] : table) {
    ADD_FAILURE() << kTableFile << ", ## " << node << ": a table for a node no loader here reads ("
                  << rows.size() << " rows)";
  }
}

TEST(ParameterTable, TheCheckSeesAMissingAndAnExtraKey) {
  // The check itself: a key the loaders read must be found, one they do not must not.
  const auto read = keysReadByEachNode();
  EXPECT_TRUE(read[0].second.count("vehicle.mass_kg"));
  EXPECT_TRUE(read[0].second.count("scenario.constraints[].keep_out"));
  EXPECT_TRUE(read[0].second.count("rectifier.qp.max_iterations"));
  EXPECT_FALSE(read[0].second.at("rectifier.qp.max_iterations").required);
  EXPECT_EQ(read[0].second.at("rectifier.qp_weight").default_value, "[1, 1, 1]");
  EXPECT_FALSE(read[0].second.count("scenario.sim_start_m"));  // the simulator's
  EXPECT_TRUE(read[1].second.count("scenario.sim_start_m"));
  EXPECT_TRUE(read[2].second.count("pilot.script[].thrust"));
  EXPECT_EQ(read[3].second.at("dev").default_value, "/dev/input/js0");
  EXPECT_EQ(unitOfSuffix("supervisor.arm_thrust_slew_pwm_per_s"), "PWM/s");
  EXPECT_EQ(unitOfSuffix("vehicle.thrust_map.c2_n_per_pwm2"), "N/PWM²");
  EXPECT_EQ(unitOfSuffix("joystick.thrust_pwm_max"), "");
  EXPECT_EQ(unitOfSuffix("scenario.constraints[].exponent_n"), "");
  EXPECT_EQ(unitOfSuffix("scenario.constraints[].clearance_m"), "m");
}

}  // namespace
}  // namespace wrapper
}  // namespace cbf_teleop
