// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
#pragma once

#include <yaml-cpp/yaml.h>

#include <string>
#include <vector>

#include "cbf_teleop/core/joystick_map.h"
#include "cbf_teleop/sim/pilot_params.h"
#include "cbf_teleop/wrapper/flight/config/yaml_reader.h"

namespace cbf_teleop {
namespace wrapper {

/// pilot_node's settings: the profile and seed, the vehicle it believes it flies
/// (config/crazyflie2.yaml), the gamepad it imitates (config/joystick/*.yaml) and the scenario
/// it aims at (config/scenarios/*.yaml).
struct PilotNodeConfig {
  PilotParams pilot;
  JoystickMapping joystick;

  /// Every rule broken: the joystick mapping's ("joystick.<key>: rule") and the pilot's
  /// ("pilot: <field>: rule", PilotParams' field names).
  std::vector<std::string> validate() const;
};

/// Loads `pilot: {profile, seed, duration_s, script}` (script: the stick script of profile
/// script, readStickScript(); optional otherwise), `vehicle`, `joystick` and `scenario`; every
/// error as "key: rule"; `out` is set only when the list is empty.
std::vector<std::string> loadPilotNodeConfig(const YAML::Node& root, PilotNodeConfig* out,
                                             KeyLog* log = nullptr);

}  // namespace wrapper
}  // namespace cbf_teleop
