// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
#include "cbf_teleop/wrapper/flight/joystick_reader.h"

#include <algorithm>
#include <cmath>

namespace cbf_teleop {
namespace wrapper {
namespace {
constexpr std::uint8_t kButton = 0x01;
constexpr std::uint8_t kAxis = 0x02;
constexpr std::uint8_t kMaxIndex = 64;
}  // namespace

float scaleJoystickAxis(std::int16_t value, double deadzone) {
  // Linux reports up and left as negative; `joy` flips the sign.
  const double v = -std::max(-32767.0, static_cast<double>(value)) / 32767.0;
  if (std::abs(v) <= deadzone) return 0.0f;
  const double scaled = (std::abs(v) - deadzone) / (1.0 - deadzone);
  return static_cast<float>(std::copysign(std::min(1.0, scaled), v));
}

bool applyJoystickEvent(std::uint8_t type, std::uint8_t number, std::int16_t value, double deadzone,
                        JoystickState* state) {
  if (number >= kMaxIndex) return false;
  if (type == kAxis) {
    if (state->axes.size() <= number) state->axes.resize(number + 1, 0.0f);
    const float v = scaleJoystickAxis(value, deadzone);
    const bool changed = state->axes[number] != v;
    state->axes[number] = v;
    return changed;
  }
  if (type == kButton) {
    if (state->buttons.size() <= number) state->buttons.resize(number + 1, 0);
    const std::int32_t v = value != 0 ? 1 : 0;
    const bool changed = state->buttons[number] != v;
    state->buttons[number] = v;
    return changed;
  }
  return false;
}

}  // namespace wrapper
}  // namespace cbf_teleop
