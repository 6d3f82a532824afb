// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
// The shipped simulator and estimator configuration loads as documented; the lock-step keys are
// optional with defaults and out-of-range values are rejected by key.
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <string>
#include <vector>

#include "cbf_teleop/wrapper/flight/config/rectifier_config.h"
#include "cbf_teleop/wrapper/flight/config/yaml_files.h"
#include "cbf_teleop/wrapper/sim/config/sim_node_config.h"

namespace cbf_teleop {
namespace wrapper {
namespace {

const std::string kConfigDir = std::string(CBF_TELEOP_SOURCE_DIR) + "/config";

YAML::Node shippedSimTree(const std::string& scenario) {
  YAML::Node tree;
  EXPECT_TRUE(mergeYamlFiles(kConfigDir, simNodeFiles(scenario), &tree).empty());
  return tree;
}

bool mentions(const std::vector<std::string>& errors, const std::string& key) {
  for (const std::string& e : errors) {
    if (e.find(key) != std::string::npos) return true;
  }
  return false;
}

TEST(SimNodeConfig, ShippedFilesLoadWithLockstepOff) {
  for (const char* scenario : {"box", "tube", "obstacle"}) {
    SCOPED_TRACE(scenario);
    SimNodeConfig config;
    const std::vector<std::string> errors = loadSimNodeConfig(shippedSimTree(scenario), &config);
    ASSERT_TRUE(errors.empty()) << errors.front();
    EXPECT_FALSE(config.lockstep);
    EXPECT_DOUBLE_EQ(config.lockstep_timeout_s, 2.0);
    EXPECT_DOUBLE_EQ(config.lockstep_joy_lag_s, 0.04);
    EXPECT_EQ(config.sim.obstacles.size(), std::string(scenario) == "obstacle" ? 1u : 0u);
  }
}

TEST(SimNodeConfig, LockstepKeysAreOptional) {
  YAML::Node tree = shippedSimTree("tube");
  tree["sim"].remove("lockstep");
  tree["sim"].remove("lockstep_timeout_s");
  SimNodeConfig config;
  EXPECT_TRUE(loadSimNodeConfig(tree, &config).empty());
  EXPECT_FALSE(config.lockstep);
  tree["sim"]["lockstep"] = true;
  EXPECT_TRUE(loadSimNodeConfig(tree, &config).empty());
  EXPECT_TRUE(config.lockstep);
}

TEST(SimNodeConfig, BadLockstepValuesAreRejectedByKey) {
  const std::vector<std::pair<std::string, double>> bad = {
      {"lockstep_timeout_s", 0.0}, {"lockstep_timeout_s", -1.0},
      {"lockstep_timeout_s", 1e9}, {"lockstep_joy_lag_s", 0.0},
      {"lockstep_joy_lag_s", 5.0}, {"lockstep_timeout_s", std::nan("")}};
  for (const auto& [key, value] : bad) {
    SCOPED_TRACE(key + " = " + std::to_string(value));
    YAML::Node tree = shippedSimTree("box");
    tree["sim"][key] = value;
    SimNodeConfig config;
    config.physics_rate_hz = -1.0;  // must stay untouched on error
    const std::vector<std::string> errors = loadSimNodeConfig(tree, &config);
    EXPECT_TRUE(mentions(errors, key));
    EXPECT_EQ(config.physics_rate_hz, -1.0);
  }
  YAML::Node tree = shippedSimTree("box");
  tree["sim"]["lockstep"] = "sometimes";
  EXPECT_TRUE(mentions(loadSimNodeConfig(tree, nullptr), "lockstep"));
}

TEST(SimNodeConfig, ValidateNamesEachBrokenSettingAlone) {
  SimNodeConfig shipped;
  ASSERT_TRUE(loadSimNodeConfig(shippedSimTree("obstacle"), &shipped).empty());
  EXPECT_TRUE(shipped.validate().empty());
  const std::vector<std::pair<std::string, void (*)(SimNodeConfig*)>> cases = {
      {"sim.physics_rate_hz: must be in [50, 2000]",
       [](SimNodeConfig* c) { c->physics_rate_hz = 10.0; }},
      {"sim.world_frame: must not be empty", [](SimNodeConfig* c) { c->world_frame.clear(); }},
      {"sim.vehicle_frame: must not be empty", [](SimNodeConfig* c) { c->vehicle_frame.clear(); }},
      {"sim.lockstep_timeout_s: must be in (0, 60]",
       [](SimNodeConfig* c) { c->lockstep_timeout_s = 0.0; }},
      {"sim.lockstep_joy_lag_s: must be in (0, 1]",
       [](SimNodeConfig* c) { c->lockstep_joy_lag_s = 2.0; }},
      {"scenario.obstacle.clearance_m: ",
       [](SimNodeConfig* c) { std::get<SuperEllipsoidSpec>(c->constraints[0]).clearance_m = -1; }},
      {"sim: mocap_rate_hz: ", [](SimNodeConfig* c) { c->sim.mocap_rate_hz = 0.0; }},
  };
  for (const auto& [expected, breakIt] : cases) {
    SimNodeConfig c = shipped;
    breakIt(&c);
    const std::vector<std::string> errors = c.validate();
    ASSERT_EQ(errors.size(), 1u) << expected;
    EXPECT_EQ(errors[0].rfind(expected, 0), 0u) << errors[0];
  }
}

TEST(EstimatorConfig, TiltAccelerationIsOnInTheShippedFileAndOffWhenAbsent) {
  YAML::Node tree;
  ASSERT_TRUE(mergeYamlFiles(kConfigDir, rectifierNodeFiles("tube"), &tree).empty());
  RectifierConfig config;
  std::vector<std::string> errors = loadRectifierConfig(tree, &config);
  ASSERT_TRUE(errors.empty()) << errors.front();
  EXPECT_TRUE(config.estimator.tilt_acceleration);
  EXPECT_TRUE(config.estimator.validate().empty());
  // Bags recorded before the key existed replay as they flew: without it, no tilt input.
  tree["estimator"].remove("tilt_acceleration");
  errors = loadRectifierConfig(tree, &config);
  ASSERT_TRUE(errors.empty()) << errors.front();
  EXPECT_FALSE(config.estimator.tilt_acceleration);
  tree["estimator"]["tilt_acceleration"] = "yes please";
  EXPECT_TRUE(mentions(loadRectifierConfig(tree, nullptr), "tilt_acceleration"));
}

}  // namespace
}  // namespace wrapper
}  // namespace cbf_teleop
