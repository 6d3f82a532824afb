// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
// NodeConfig::validate() and RectifierConfig::validate() judge a configuration as it stands,
// without the files it came from: GIVEN the shipped configuration WHEN one value is changed in
// the struct THEN validate() names that key and its rule, and nothing else; the rules across
// files (landing height below the floor, poles for the rate) name the file's key.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "cbf_teleop/wrapper/flight/config/node_config.h"
#include "shipped_config.h"

namespace cbf_teleop {
namespace wrapper {
namespace {

NodeConfig shipped(const std::string& scenario = "box") {
  NodeConfig config;
  const std::vector<std::string> errors = loadNodeConfig(shippedNodeTree(scenario), &config);
  EXPECT_TRUE(errors.empty()) << errors.front();
  return config;
}

std::string joined(const std::vector<std::string>& errors) {
  std::string s;
  for (const std::string& e : errors) s += (s.empty() ? "" : "\n") + e;
  return s;
}

TEST(NodeConfigValidate, TheShippedConfigurationIsValid) {
  for (const char* scenario : {"box", "tube", "obstacle"}) {
    EXPECT_EQ(joined(shipped(scenario).validate()), "") << scenario;
  }
}

TEST(NodeConfigValidate, EachBrokenNodeSettingIsNamedAlone) {
  struct Case {
    const char* expected;
    void (*breakIt)(NodeConfig*);
  };
  const Case cases[] = {
      {"node.rate_hz: must be in [10, 1000] (the firmware levels out after 0.5 s without "
       "commands)",
       [](NodeConfig* c) { c->rate_hz = 5.0; }},
      {"node.world_frame: must not be empty", [](NodeConfig* c) { c->world_frame.clear(); }},
      {"node.vehicle_frame: must not be empty with pose_source: tf",
       [](NodeConfig* c) {
         c->pose_from_tf = true;
         c->vehicle_frame.clear();
       }},
      {"node.marker_rate_hz: must be in [1, 60]", [](NodeConfig* c) { c->marker_rate_hz = 0.5; }},
      {"node.emergency_timeout_s: must be in (0, 5]",
       [](NodeConfig* c) { c->emergency_timeout_s = std::nan(""); }},
      {"node.shutdown_zero_s: must be in [0.1, 5]", [](NodeConfig* c) { c->shutdown_zero_s = 6; }},
      {"node.roll_trim_deg: must be in [-10, 10]", [](NodeConfig* c) { c->trim.roll_deg = -11; }},
      {"node.pitch_trim_deg: must be in [-10, 10]", [](NodeConfig* c) { c->trim.pitch_deg = 11; }},
      {"estimator.latency_compensation_s: must be in [0, 0.2]",
       [](NodeConfig* c) { c->rectifier.latency_compensation_s = -0.01; }},
  };
  for (const Case& k : cases) {
    NodeConfig c = shipped();
    k.breakIt(&c);
    EXPECT_EQ(joined(c.validate()), k.expected);
  }
  NodeConfig c = shipped();
  c.emergency_service = "bad name!";
  c.link_topic = "rssi level";
  const std::vector<std::string> errors = c.validate();
  ASSERT_EQ(errors.size(), 2u) << joined(errors);
  EXPECT_EQ(errors[0].rfind("node.emergency_service: must be a valid ROS name or empty (", 0), 0u);
  EXPECT_EQ(errors[1].rfind("node.link_topic: must be a valid ROS name or empty (", 0), 0u);
}

TEST(NodeConfigValidate, RulesAcrossFilesNameTheKeyOfTheFileThatSetIt) {
  NodeConfig c = shipped("box");
  c.supervisor.landed_height_m = 0.7;  // above the box's floor at 0.6 m
  EXPECT_EQ(joined(c.validate()),
            "supervisor.landed_height_m: must be below the lowest floor of the scenario (0.6 m), "
            "or the joystick-lost landing disarms in the air");

  c = shipped("box");
  c.rate_hz = 20.0;  // poles must be <= 0.2 * rate_hz = 4 /s; the vertical ones are 8 /s
  std::vector<std::string> errors = c.validate();
  ASSERT_FALSE(errors.empty());
  EXPECT_EQ(errors[0].rfind("rectifier.poles.vertical_per_s: both poles must be <= 4", 0), 0u)
      << joined(errors);
  c.rectifier.poles_from_scenario = true;
  errors = c.validate();
  ASSERT_FALSE(errors.empty());
  EXPECT_EQ(errors[0].rfind("scenario.poles.vertical_per_s: both poles must be <= 4", 0), 0u)
      << joined(errors);
}

TEST(NodeConfigValidate, RulesAcrossFilesWaitForAValidRectifierPart) {
  // With the scenario broken the floor is unknown: only the scenario's error, not a landing
  // height judged against a floor that does not exist.
  NodeConfig c = shipped("box");
  c.supervisor.landed_height_m = 0.7;
  std::get<BoxSpec>(c.rectifier.constraints[0]).max_m.z() = 0.5;  // below its own floor
  const std::vector<std::string> errors = c.validate();
  ASSERT_EQ(errors.size(), 1u) << joined(errors);
  EXPECT_EQ(errors[0].rfind("scenario.box.max_m: must be greater than min_m", 0), 0u) << errors[0];
}

}  // namespace
}  // namespace wrapper
}  // namespace cbf_teleop
