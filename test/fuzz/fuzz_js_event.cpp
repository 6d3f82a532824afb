// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
// libFuzzer target: the Linux joystick decoder of joystick_node (applyJoystickEvent(),
// scaleJoystickAxis()) fed a raw js_event stream as read(2) returns it from /dev/input/js*
// (8 bytes each: u32 time, s16 value, u8 type, u8 number; any type, INIT flag, index and value),
// with a deadzone from the input, and the state it builds decoded by mapJoystick() with the
// package's mappings, as the rectifier does. Axes must stay in [-1, 1], arrays within the 64
// indices, and every reading finite and within the mapping's limits. A violation aborts.
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "cbf_teleop/core/joystick_map.h"
#include "cbf_teleop/wrapper/flight/joystick_reader.h"

namespace {

void fail(const char* what) {
  std::fprintf(stderr, "fuzz_js_event: %s\n", what);
  std::abort();
}

constexpr std::uint8_t kJsEventInit = 0x80;  // linux/joystick.h JS_EVENT_INIT

void decode(const cbf_teleop::JoystickMapping& m, const cbf_teleop::wrapper::JoystickState& s) {
  const cbf_teleop::JoystickReading r = cbf_teleop::mapJoystick(m, s.axes, s.buttons);
  if (!r.valid) return;
  const auto& c = r.pilot;
  if (!(std::abs(c.roll_rad) <= m.max_roll_rad && std::abs(c.pitch_rad) <= m.max_pitch_rad &&
        std::abs(c.yaw_rate_radps) <= m.max_yaw_rate_radps && c.thrust_pwm >= 0.0 &&
        c.thrust_pwm <= m.thrust_pwm_max)) {
    fail("a decoded command is out of the mapping's range");
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* bytes, std::size_t size) {
  if (size < 1) return 0;
  // Deadzone in [0, 0.9] (joystick_node's documented range), from the first byte.
  const double deadzone = 0.9 * bytes[0] / 255.0;
  cbf_teleop::wrapper::JoystickState state;
  const cbf_teleop::JoystickMapping xbox = cbf_teleop::xbox360Mapping();
  const cbf_teleop::JoystickMapping f310 = cbf_teleop::f310DirectInputMapping();
  for (std::size_t at = 1; at + 8 <= size; at += 8) {
    std::int16_t value;
    std::memcpy(&value, bytes + at + 4, sizeof(value));
    const std::uint8_t type = bytes[at + 6] & static_cast<std::uint8_t>(~kJsEventInit);
    const std::uint8_t number = bytes[at + 7];
    cbf_teleop::wrapper::applyJoystickEvent(type, number, value, deadzone, &state);
    if (state.axes.size() > 64 || state.buttons.size() > 64) fail("more than 64 axes or buttons");
    for (float a : state.axes) {
      if (!(a >= -1.0f && a <= 1.0f)) fail("an axis outside [-1, 1]");
    }
    for (std::int32_t b : state.buttons) {
      if (b != 0 && b != 1) fail("a button that is not 0 or 1");
    }
    decode(xbox, state);
    decode(f310, state);
  }
  return 0;
}
