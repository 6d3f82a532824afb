// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace cbf_teleop {
namespace wrapper {

/// Axes and buttons of a gamepad as the ROS `joy` driver reports them, from Linux joystick API
/// events (linux/joystick.h): axis value v ∈ [−32767, 32767] → −v/32767 (so stick up and stick
/// left read +1, as in `joy`), with the same scaled deadzone; buttons 0/1.
struct JoystickState {
  std::vector<float> axes;
  std::vector<std::int32_t> buttons;
};

/// Applies one event. `type` has JS_EVENT_INIT masked off; 0x01 = button, 0x02 = axis. Events
/// for indices beyond 64 are ignored. Returns true if the state changed.
bool applyJoystickEvent(std::uint8_t type, std::uint8_t number, std::int16_t value, double deadzone,
                        JoystickState* state);

/// The `joy` driver's axis scaling with deadzone d ∈ [0, 0.9]: 0 inside, rescaled outside.
float scaleJoystickAxis(std::int16_t value, double deadzone);

}  // namespace wrapper
}  // namespace cbf_teleop
