// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
#pragma once

#include "cbf_teleop/core/joystick_map.h"
#include "cbf_teleop/wrapper/flight/config/yaml_reader.h"

namespace cbf_teleop {
namespace wrapper {

/// Reads a joystick mapping from `joystick` (angles in degrees in the file).
JoystickMapping readJoystickMapping(YamlReader joystick);

}  // namespace wrapper
}  // namespace cbf_teleop
