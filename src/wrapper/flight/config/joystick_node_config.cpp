// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
#include "cbf_teleop/wrapper/flight/config/joystick_node_config.h"

#include "cbf_teleop/core/param_range.h"

namespace cbf_teleop {
namespace wrapper {

std::vector<std::string> JoystickNodeConfig::validate() const {
  std::vector<std::string> errors;
  if (dev.empty()) errors.emplace_back("dev: must not be empty");
  checkRange("deadzone", deadzone, closedRange(0.0, 0.9), &errors);
  checkRange("autorepeat_rate_hz", autorepeat_rate_hz, closedRange(0.0, 1000.0), &errors);
  checkRange("reconnect_silence_s", reconnect_silence_s, closedRange(0.0, 10.0), &errors);
  checkRange("rumble_max_rate_hz", rumble_max_rate_hz, openClosedRange(0.0, 100.0), &errors);
  return errors;
}

std::vector<std::string> loadJoystickNodeConfig(const YAML::Node& root, JoystickNodeConfig* out,
                                                KeyLog* log) {
  std::vector<std::string> errors;
  YamlReader top(root, "", &errors, log);
  JoystickNodeConfig config;
  config.dev = top.text("dev", "/dev/input/js0");
  config.deadzone = top.number("deadzone", 0.05);
  config.autorepeat_rate_hz = top.number("autorepeat_rate_hz", 50.0);
  config.reconnect_silence_s = top.number("reconnect_silence_s", 2.5);
  config.dev_ff = top.text("dev_ff", "");
  config.rumble_max_rate_hz = top.number("rumble_max_rate_hz", 20.0);
  top.rejectUnknownKeys();
  return acceptIfValid(std::move(config), std::move(errors), out);
}

}  // namespace wrapper
}  // namespace cbf_teleop
