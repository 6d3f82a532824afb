// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
#include "cbf_teleop/wrapper/flight/config/joystick_config.h"

#include "cbf_teleop/core/angles.h"

namespace cbf_teleop {
namespace wrapper {

JoystickMapping readJoystickMapping(YamlReader j) {
  JoystickMapping m;
  m.roll_axis = j.integer("roll_axis");
  m.roll_sign = j.integer("roll_sign");
  m.pitch_axis = j.integer("pitch_axis");
  m.pitch_sign = j.integer("pitch_sign");
  m.yaw_rate_axis = j.integer("yaw_rate_axis");
  m.yaw_rate_sign = j.integer("yaw_rate_sign");
  m.thrust_axis = j.integer("thrust_axis");
  m.thrust_sign = j.integer("thrust_sign");
  m.max_roll_rad = j.number("max_roll_deg") * kDegToRad;
  m.max_pitch_rad = j.number("max_pitch_deg") * kDegToRad;
  m.max_yaw_rate_radps = j.number("max_yaw_rate_dps") * kDegToRad;
  m.deadzone = j.number("deadzone");
  m.thrust_zero_below = j.number("thrust_zero_below");
  m.thrust_pwm_min_flying = j.number("thrust_pwm_min_flying");
  m.thrust_pwm_max = j.number("thrust_pwm_max");
  m.thrust_exponent = j.number("thrust_exponent");
  m.arm_button = j.integer("arm_button");
  m.disarm_button = j.integer("disarm_button");
  m.emergency_button = j.integer("emergency_button");
  j.text("name", "");
  j.rejectUnknownKeys();
  return m;
}

}  // namespace wrapper
}  // namespace cbf_teleop
