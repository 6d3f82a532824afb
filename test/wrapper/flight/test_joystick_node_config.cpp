// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
// joystick_node's parameters: GIVEN no parameters THEN the `joy` driver's defaults; GIVEN one bad
// or unknown parameter THEN the loader names that key and its rule and leaves the output alone.
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <string>
#include <vector>

#include "cbf_teleop/wrapper/flight/config/joystick_node_config.h"

namespace cbf_teleop {
namespace wrapper {
namespace {

std::string joined(const std::vector<std::string>& errors) {
  std::string s;
  for (const std::string& e : errors) s += (s.empty() ? "" : "\n") + e;
  return s;
}

TEST(JoystickNodeConfig, NoParametersGiveTheJoyDriversDefaults) {
  JoystickNodeConfig config;
  EXPECT_EQ(joined(loadJoystickNodeConfig(YAML::Node(YAML::NodeType::Map), &config)), "");
  EXPECT_EQ(config.dev, "/dev/input/js0");
  EXPECT_EQ(config.deadzone, 0.05);
  EXPECT_EQ(config.autorepeat_rate_hz, 50.0);
  EXPECT_EQ(config.reconnect_silence_s, 2.5);
}

TEST(JoystickNodeConfig, EachBadParameterIsNamedAlone) {
  struct Case {
    const char* yaml;
    const char* expected;
  };
  const Case cases[] = {
      {"{dev: ''}", "dev: must not be empty"},
      {"{deadzone: 0.95}", "deadzone: must be in [0, 0.9]"},
      {"{deadzone: -0.1}", "deadzone: must be in [0, 0.9]"},
      {"{autorepeat_rate_hz: 2000}", "autorepeat_rate_hz: must be in [0, 1000]"},
      {"{autorepeat_rate_hz: .nan}", "autorepeat_rate_hz:"},
      {"{reconnect_silence_s: 11}", "reconnect_silence_s: must be in [0, 10]"},
      {"{autorepeat_rate: 50}", "autorepeat_rate: unknown key"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.yaml);
    JoystickNodeConfig config;
    config.dev = "untouched";
    const std::vector<std::string> errors = loadJoystickNodeConfig(YAML::Load(c.yaml), &config);
    ASSERT_EQ(errors.size(), 1u) << joined(errors);
    EXPECT_EQ(errors[0].rfind(c.expected, 0), 0u) << errors[0];
    EXPECT_EQ(config.dev, "untouched");
  }
}

}  // namespace
}  // namespace wrapper
}  // namespace cbf_teleop
