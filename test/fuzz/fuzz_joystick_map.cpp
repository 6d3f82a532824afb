// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
// libFuzzer target: JoystickMapping::validate(), mapJoystick() and encodeJoystick() with
// arbitrary mappings (any index, sign and range; only those validate() accepts are used, as the
// node does) and arbitrary joy messages (any length, NaN/Inf/huge axes, any button value).
// A valid reading must carry a finite command within the mapping's limits; an invalid one a zero
// command (its buttons are still read); encode → map must round-trip the buttons. A violation
// aborts.
#include <fuzzer/FuzzedDataProvider.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <vector>

#include "cbf_teleop/core/joystick_map.h"

namespace {

using cbf_teleop::JoystickMapping;
using cbf_teleop::JoystickReading;

void fail(const char* what) {
  std::fprintf(stderr, "fuzz_joystick_map: %s\n", what);
  std::abort();
}

/// An index: usually small, sometimes anything an int holds (INT_MAX overflowed 1 + index).
int index(FuzzedDataProvider& data) {
  return data.ConsumeBool() ? data.ConsumeIntegralInRange<int>(-1, 12)
                            : data.ConsumeIntegral<int>();
}

double value(FuzzedDataProvider& data, double lo, double hi) {
  return data.ConsumeBool() ? data.ConsumeFloatingPointInRange<double>(lo, hi)
                            : data.ConsumeFloatingPoint<double>();
}

JoystickMapping mapping(FuzzedDataProvider& data) {
  JoystickMapping m =
      data.ConsumeBool() ? cbf_teleop::xbox360Mapping() : cbf_teleop::f310DirectInputMapping();
  if (data.ConsumeBool()) return m;
  m.roll_axis = index(data);
  m.pitch_axis = index(data);
  m.yaw_rate_axis = index(data);
  m.thrust_axis = index(data);
  m.roll_sign = data.ConsumeIntegralInRange<int>(-2, 2);
  m.pitch_sign = data.ConsumeIntegralInRange<int>(-2, 2);
  m.yaw_rate_sign = data.ConsumeIntegralInRange<int>(-2, 2);
  m.thrust_sign = data.ConsumeIntegralInRange<int>(-2, 2);
  m.max_roll_rad = value(data, 0.0, 1.1);
  m.max_pitch_rad = value(data, 0.0, 1.1);
  m.max_yaw_rate_radps = value(data, 0.0, 7.0);
  m.deadzone = value(data, 0.0, 0.6);
  m.thrust_zero_below = value(data, -1.1, 1.1);
  m.thrust_pwm_max = value(data, 0.0, 70000.0);
  m.thrust_pwm_min_flying = value(data, 0.0, 70000.0);
  m.thrust_exponent = value(data, 0.1, 6.0);
  m.arm_button = index(data);
  m.disarm_button = index(data);
  m.emergency_button = index(data);
  return m;
}

float axis(FuzzedDataProvider& data) {
  switch (data.ConsumeIntegralInRange<int>(0, 3)) {
    case 0:
      return data.ConsumeFloatingPointInRange<float>(-1.0f, 1.0f);
    case 1:
      return data.ConsumeFloatingPointInRange<float>(-1.1f, 1.1f);
    case 2:
      return data.ConsumeFloatingPoint<float>();
    default:
      return data.ConsumeBool() ? std::nanf("") : INFINITY;
  }
}

void checkReading(const JoystickMapping& m, const JoystickReading& r) {
  const auto& c = r.pilot;
  if (!r.valid) {
    if (c.roll_rad != 0.0 || c.pitch_rad != 0.0 || c.yaw_rate_radps != 0.0 || c.thrust_pwm != 0.0)
      fail("invalid reading with a non-zero command");
    // Its buttons are still read (an emergency must not be lost to a broken stick): nothing
    // to check about them beyond what the supervisor does with them.
    return;
  }
  if (!(std::abs(c.roll_rad) <= m.max_roll_rad)) fail("roll beyond max_roll_rad");
  if (!(std::abs(c.pitch_rad) <= m.max_pitch_rad)) fail("pitch beyond max_pitch_rad");
  if (!(std::abs(c.yaw_rate_radps) <= m.max_yaw_rate_radps)) fail("yaw rate beyond its max");
  if (!(c.thrust_pwm >= 0.0 && c.thrust_pwm <= m.thrust_pwm_max)) {
    std::fprintf(stderr, "thrust %.17g PWM, thrust_pwm_max %.17g, min flying %.17g\n", c.thrust_pwm,
                 m.thrust_pwm_max, m.thrust_pwm_min_flying);
    fail("thrust out of range");
  }
  if (r.thrust_stick_low != (c.thrust_pwm == 0.0)) fail("thrust_stick_low disagrees");
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* bytes, std::size_t size) {
  FuzzedDataProvider data(bytes, size);
  const JoystickMapping m = mapping(data);
  if (!m.validate().empty()) return 0;  // the node refuses to start with such a mapping
  if (m.requiredAxes() < 1 || m.requiredButtons() < 1) fail("required sizes < 1");

  // A joy message of any length (up to a little more than the mapping needs).
  const int max_axes = std::min(m.requiredAxes(), 64) + 2;
  const int max_buttons = std::min(m.requiredButtons(), 64) + 2;
  std::vector<float> axes(data.ConsumeIntegralInRange<int>(0, max_axes));
  std::vector<std::int32_t> buttons(data.ConsumeIntegralInRange<int>(0, max_buttons));
  for (float& a : axes) a = axis(data);
  for (std::int32_t& b : buttons) b = data.ConsumeIntegral<std::int32_t>();
  const JoystickReading r = cbf_teleop::mapJoystick(
      m, axes.empty() ? nullptr : axes.data(), static_cast<int>(axes.size()),
      buttons.empty() ? nullptr : buttons.data(), static_cast<int>(buttons.size()));
  checkReading(m, r);

  // Encode a command (anything, clamped by the encoder) and decode it again.
  cbf_teleop::CrazyflieCommand c;
  c.roll_rad = value(data, -1.0, 1.0);
  c.pitch_rad = value(data, -1.0, 1.0);
  c.yaw_rate_radps = value(data, -7.0, 7.0);
  c.thrust_pwm = value(data, -1.0, 70000.0);
  if (!std::isfinite(c.roll_rad) || !std::isfinite(c.pitch_rad) ||
      !std::isfinite(c.yaw_rate_radps) || !std::isfinite(c.thrust_pwm)) {
    return 0;  // encodeJoystick() is for scripted pilots with finite commands
  }
  const bool arm = data.ConsumeBool(), disarm = data.ConsumeBool(), emergency = data.ConsumeBool();
  if (m.requiredAxes() > 1024 || m.requiredButtons() > 1024) return 0;  // no real gamepad
  std::vector<float> enc_axes(static_cast<std::size_t>(m.requiredAxes()));
  std::vector<std::int32_t> enc_buttons(static_cast<std::size_t>(m.requiredButtons()));
  if (!cbf_teleop::encodeJoystick(m, c, arm, disarm, emergency, enc_axes.data(),
                                  static_cast<int>(enc_axes.size()), enc_buttons.data(),
                                  static_cast<int>(enc_buttons.size()))) {
    fail("encodeJoystick refused buffers of the required size");
  }
  const JoystickReading back =
      cbf_teleop::mapJoystick(m, enc_axes.data(), static_cast<int>(enc_axes.size()),
                              enc_buttons.data(), static_cast<int>(enc_buttons.size()));
  if (!back.valid) fail("an encoded command does not decode");
  checkReading(m, back);
  if (back.arm != arm || back.disarm != disarm || back.emergency != emergency) {
    fail("buttons do not round-trip");
  }
  return 0;
}
