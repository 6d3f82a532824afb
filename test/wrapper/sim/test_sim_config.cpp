// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
// The shipped simulator and estimator configuration loads as documented; the lock-step keys are
// optional with defaults and out-of-range values are rejected by key.
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <string>
#include <vector>

#include "cbf_teleop/wrapper/flight/config.h"
#include "cbf_teleop/wrapper/sim/sim_node.h"

namespace cbf_teleop {
namespace wrapper {
namespace {

YAML::Node shippedSimTree(const std::string& scenario) {
  const std::string dir = std::string(CBF_TELEOP_SOURCE_DIR) + "/config/";
  YAML::Node tree = mergeYaml(YAML::LoadFile(dir + "sim.yaml"),
                              YAML::LoadFile(dir + "scenarios/" + scenario + ".yaml"));
  tree["start_m"] = std::vector<double>{0.7, 0.0, 0.0};
  tree["start_yaw_deg"] = 0.0;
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

TEST(EstimatorConfig, TiltAccelerationIsOnInTheShippedFileAndOffWhenAbsent) {
  const std::string dir = std::string(CBF_TELEOP_SOURCE_DIR) + "/config/";
  YAML::Node tree = mergeYaml(
      mergeYaml(YAML::LoadFile(dir + "crazyflie2.yaml"), YAML::LoadFile(dir + "rectifier.yaml")),
      YAML::LoadFile(dir + "scenarios/tube.yaml"));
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
