// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
#pragma once

#include <yaml-cpp/yaml.h>

#include <string>
#include <vector>

#include "cbf_teleop/wrapper/flight/config/yaml_reader.h"

namespace cbf_teleop {
namespace wrapper {

/// joystick_node's settings (its private parameters; doc/parameters.md): a gamepad
/// through the Linux joystick API.
struct JoystickNodeConfig {
  std::string dev;                  ///< The joystick device, not empty.
  double deadzone = 0.0;            ///< Share of full stick reported as 0, [0, 0.9].
  double autorepeat_rate_hz = 0.0;  ///< Repeat the last state this often, [0, 1000]; 0: never.
  /// Silence after losing an open device before opening one again, [0, 10]; longer than the
  /// rectifier's joystick timeout, so a replugged pad is a new gamepad there.
  double reconnect_silence_s = 0.0;
  /// The pad's force-feedback event device: "" finds the joystick's own in sysfs, "none" turns
  /// the rumble off.
  std::string dev_ff;
  double rumble_max_rate_hz = 0.0;  ///< Rumble updates at most this often, (0, 100].

  /// Every rule broken, as "key: rule".
  std::vector<std::string> validate() const;
};

/// Reads `dev`, `deadzone`, `autorepeat_rate_hz`, `reconnect_silence_s`, `dev_ff` and
/// `rumble_max_rate_hz` (none of them flies the vehicle: each has a default, the one of the `joy`
/// driver's where it has one) and validates them; every error as
/// "key: rule", `out` set only when the list is empty.
std::vector<std::string> loadJoystickNodeConfig(const YAML::Node& root, JoystickNodeConfig* out,
                                                KeyLog* log = nullptr);

}  // namespace wrapper
}  // namespace cbf_teleop
