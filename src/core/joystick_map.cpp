// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
#include "cbf_teleop/core/joystick_map.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "cbf_teleop/core/angles.h"
#include "cbf_teleop/core/param_range.h"

namespace cbf_teleop {
namespace {

constexpr double kMaxTilt_rad = 60.0 * kDegToRad;
constexpr double kMaxYawRate_radps = 2.0 * kPi;
// crazyflie_server clamps cmd_vel's linear.z to 60000.
constexpr double kPwmUpperLimit = 60000.0;

bool validIndex(int index) { return index >= 0 && index <= kMaxJoystickIndex; }

void checkIndex(const char* key, int index, std::vector<std::string>* errors) {
  if (!validIndex(index)) errors->push_back(std::string(key) + ": must be in [0, 255]");
}

void checkAxis(const char* index_key, int index, const char* sign_key, int sign,
               std::vector<std::string>* errors) {
  checkIndex(index_key, index, errors);
  if (sign != 1 && sign != -1) errors->push_back(std::string(sign_key) + ": must be 1 or -1");
}

/// 1 + max_index without overflowing int.
int countFor(int max_index) {
  return max_index < std::numeric_limits<int>::max() ? max_index + 1 : max_index;
}

/// buttons[index] != 0 when index is inside the array; false otherwise.
bool pressed(const std::int32_t* buttons, int num_buttons, int index) {
  return buttons != nullptr && index >= 0 && index < num_buttons && buttons[index] != 0;
}

double applyDeadzone(double s, double deadzone) {
  const double magnitude = std::fabs(s);
  if (magnitude <= deadzone) return 0.0;
  return std::copysign((magnitude - deadzone) / (1.0 - deadzone), s);
}

// Inverse of applyDeadzone on [−1, 1]: 0 stays 0 (the centre of the deadzone).
double removeDeadzone(double v, double deadzone) {
  if (v == 0.0) return 0.0;
  return std::copysign(deadzone + std::fabs(v) * (1.0 - deadzone), v);
}

double thrustFromStick(const JoystickMapping& m, double s) {
  if (s <= m.thrust_zero_below) return 0.0;
  const double x = (s - m.thrust_zero_below) / (1.0 - m.thrust_zero_below);
  const double shaped = m.thrust_exponent == 1.0 ? x : std::pow(x, m.thrust_exponent);
  // min(): min + (max − min)·1 can round one ulp above max (found by fuzz_joystick_map).
  return std::min(m.thrust_pwm_max,
                  m.thrust_pwm_min_flying + (m.thrust_pwm_max - m.thrust_pwm_min_flying) * shaped);
}

double finiteOrZero(double v) { return std::isfinite(v) ? v : 0.0; }

JoystickReading invalid(JoystickReading r, JoystickError error, const char* message, int index) {
  r.valid = false;
  r.error = error;
  r.message = message;
  r.error_index = index;
  return r;
}

}  // namespace

std::vector<std::string> JoystickMapping::validate() const {
  std::vector<std::string> errors;
  checkAxis("roll_axis", roll_axis, "roll_sign", roll_sign, &errors);
  checkAxis("pitch_axis", pitch_axis, "pitch_sign", pitch_sign, &errors);
  checkAxis("yaw_rate_axis", yaw_rate_axis, "yaw_rate_sign", yaw_rate_sign, &errors);
  checkAxis("thrust_axis", thrust_axis, "thrust_sign", thrust_sign, &errors);
  const int axes[4] = {roll_axis, pitch_axis, yaw_rate_axis, thrust_axis};
  bool axes_distinct = true;
  for (int i = 0; i < 4; ++i) {
    for (int j = i + 1; j < 4; ++j) axes_distinct = axes_distinct && axes[i] != axes[j];
  }
  if (!axes_distinct) {
    errors.emplace_back(
        "roll_axis: roll_axis, pitch_axis, yaw_rate_axis and thrust_axis must be distinct");
  }

  const ParamRange tilt = openClosedRange(0.0, kMaxTilt_rad).shownIn(kRadToDeg, "");
  checkRange("max_roll_deg", max_roll_rad, tilt, &errors);
  checkRange("max_pitch_deg", max_pitch_rad, tilt, &errors);
  checkRange("max_yaw_rate_dps", max_yaw_rate_radps,
             openClosedRange(0.0, kMaxYawRate_radps).shownIn(kRadToDeg, ""), &errors);
  checkRange("deadzone", deadzone, closedRange(0.0, 0.5), &errors);

  checkRange("thrust_zero_below", thrust_zero_below, closedOpenRange(-1.0, 1.0), &errors);
  const bool max_ok =
      checkRange("thrust_pwm_max", thrust_pwm_max, openClosedRange(0.0, kPwmUpperLimit), &errors);
  if (!atLeast(0.0).contains(thrust_pwm_min_flying)) {
    errors.emplace_back("thrust_pwm_min_flying: must be finite and >= 0");
  } else if (max_ok && thrust_pwm_min_flying > thrust_pwm_max) {
    errors.emplace_back("thrust_pwm_min_flying: must be <= thrust_pwm_max");
  }
  checkRange("thrust_exponent", thrust_exponent, closedRange(0.2, 5.0), &errors);

  checkIndex("arm_button", arm_button, &errors);
  checkIndex("disarm_button", disarm_button, &errors);
  checkIndex("emergency_button", emergency_button, &errors);
  if (arm_button == disarm_button || arm_button == emergency_button ||
      disarm_button == emergency_button) {
    errors.emplace_back(
        "arm_button: arm_button, disarm_button and emergency_button must be distinct");
  }
  return errors;
}

int JoystickMapping::requiredAxes() const {
  return countFor(std::max(std::max(roll_axis, pitch_axis), std::max(yaw_rate_axis, thrust_axis)));
}

int JoystickMapping::requiredButtons() const {
  return countFor(std::max(arm_button, std::max(disarm_button, emergency_button)));
}

JoystickMapping xbox360Mapping() {
  JoystickMapping m;
  m.roll_axis = 3;  // right stick horizontal, left = +1
  m.roll_sign = -1;
  m.pitch_axis = 4;  // right stick vertical, up = +1
  m.pitch_sign = 1;
  m.yaw_rate_axis = 0;  // left stick horizontal, left = +1
  m.yaw_rate_sign = 1;
  m.thrust_axis = 1;  // left stick vertical, up = +1
  m.thrust_sign = 1;
  m.max_roll_rad = 30.0 * kDegToRad;
  m.max_pitch_rad = 30.0 * kDegToRad;
  m.max_yaw_rate_radps = 200.0 * kDegToRad;
  m.deadzone = 0.0;
  m.thrust_zero_below = 0.0;
  m.thrust_pwm_min_flying = 0.0;
  m.thrust_pwm_max = 60000.0;
  m.thrust_exponent = 1.0;
  m.arm_button = 7;        // Start
  m.disarm_button = 6;     // Back
  m.emergency_button = 1;  // B
  return m;
}

JoystickMapping f310DirectInputMapping() {
  JoystickMapping m = xbox360Mapping();
  m.roll_axis = 2;
  m.pitch_axis = 3;
  m.yaw_rate_axis = 0;
  m.thrust_axis = 1;
  m.arm_button = 9;        // Start
  m.disarm_button = 8;     // Back
  m.emergency_button = 2;  // B
  return m;
}

const char* toString(JoystickError error) {
  switch (error) {
    case JoystickError::kNone:
      return "none";
    case JoystickError::kTooFewAxes:
      return "too few axes";
    case JoystickError::kTooFewButtons:
      return "too few buttons";
    case JoystickError::kNonFiniteAxis:
      return "non-finite axis";
    case JoystickError::kAxisOutOfRange:
      return "axis out of range";
  }
  return "unknown";
}

JoystickReading mapJoystick(const JoystickMapping& mapping, const float* axes, int num_axes,
                            const std::int32_t* buttons, int num_buttons) {
  // The buttons first: an invalid message still carries its emergency and disarm requests.
  JoystickReading buttons_only;
  buttons_only.arm = pressed(buttons, num_buttons, mapping.arm_button);
  buttons_only.disarm = pressed(buttons, num_buttons, mapping.disarm_button);
  buttons_only.emergency = pressed(buttons, num_buttons, mapping.emergency_button);
  const int indices[4] = {mapping.roll_axis, mapping.pitch_axis, mapping.yaw_rate_axis,
                          mapping.thrust_axis};
  bool axes_readable = axes != nullptr;
  for (int index : indices) axes_readable = axes_readable && index >= 0 && index < num_axes;
  if (!axes_readable) {
    return invalid(buttons_only, JoystickError::kTooFewAxes,
                   "joystick: too few axes for the mapping", -1);
  }
  const int button_indices[3] = {mapping.arm_button, mapping.disarm_button,
                                 mapping.emergency_button};
  bool buttons_readable = buttons != nullptr;
  for (int index : button_indices) {
    buttons_readable = buttons_readable && index >= 0 && index < num_buttons;
  }
  if (!buttons_readable) {
    return invalid(buttons_only, JoystickError::kTooFewButtons,
                   "joystick: too few buttons for the mapping", -1);
  }
  const int signs[4] = {mapping.roll_sign, mapping.pitch_sign, mapping.yaw_rate_sign,
                        mapping.thrust_sign};
  double s[4];
  for (int k = 0; k < 4; ++k) {
    const double raw = axes[indices[k]];
    if (!std::isfinite(raw)) {
      return invalid(buttons_only, JoystickError::kNonFiniteAxis, "joystick: NaN or infinite axis",
                     indices[k]);
    }
    if (std::fabs(raw) > kJoystickAxisTolerance) {
      return invalid(buttons_only, JoystickError::kAxisOutOfRange,
                     "joystick: axis outside [-1.05, 1.05]", indices[k]);
    }
    s[k] = signs[k] * std::clamp(raw, -1.0, 1.0);
  }

  JoystickReading r = buttons_only;
  r.valid = true;
  r.pilot.roll_rad = mapping.max_roll_rad * applyDeadzone(s[0], mapping.deadzone);
  r.pilot.pitch_rad = mapping.max_pitch_rad * applyDeadzone(s[1], mapping.deadzone);
  r.pilot.yaw_rate_radps = mapping.max_yaw_rate_radps * applyDeadzone(s[2], mapping.deadzone);
  r.pilot.thrust_pwm = thrustFromStick(mapping, s[3]);
  r.thrust_stick_low = r.pilot.thrust_pwm == 0.0;
  r.thrust_stick_bottom = s[3] <= kThrustStickBottom;
  return r;
}

JoystickReading mapJoystick(const JoystickMapping& mapping, const std::vector<float>& axes,
                            const std::vector<std::int32_t>& buttons) {
  return mapJoystick(mapping, axes.data(), static_cast<int>(axes.size()), buttons.data(),
                     static_cast<int>(buttons.size()));
}

bool encodeJoystick(const JoystickMapping& mapping, const CrazyflieCommand& command, bool arm,
                    bool disarm, bool emergency, float* axes, int num_axes, std::int32_t* buttons,
                    int num_buttons) {
  if (axes == nullptr || buttons == nullptr || num_axes < mapping.requiredAxes() ||
      num_buttons < mapping.requiredButtons()) {
    return false;
  }
  std::fill(axes, axes + num_axes, 0.0f);
  std::fill(buttons, buttons + num_buttons, 0);

  const auto stick = [&](double value, double full_scale) {
    const double v = std::clamp(finiteOrZero(value) / full_scale, -1.0, 1.0);
    return removeDeadzone(v, mapping.deadzone);
  };
  axes[mapping.roll_axis] =
      static_cast<float>(mapping.roll_sign * stick(command.roll_rad, mapping.max_roll_rad));
  axes[mapping.pitch_axis] =
      static_cast<float>(mapping.pitch_sign * stick(command.pitch_rad, mapping.max_pitch_rad));
  axes[mapping.yaw_rate_axis] = static_cast<float>(
      mapping.yaw_rate_sign * stick(command.yaw_rate_radps, mapping.max_yaw_rate_radps));

  const double pwm = std::clamp(finiteOrZero(command.thrust_pwm), 0.0, mapping.thrust_pwm_max);
  double s_thrust = -1.0;  // 0 PWM: stick fully down (always ≤ thrust_zero_below).
  if (pwm > 0.0) {
    const double span = mapping.thrust_pwm_max - mapping.thrust_pwm_min_flying;
    const double shaped =
        span > 0.0 ? std::max(0.0, pwm - mapping.thrust_pwm_min_flying) / span : 1.0;
    const double x =
        mapping.thrust_exponent == 1.0 ? shaped : std::pow(shaped, 1.0 / mapping.thrust_exponent);
    s_thrust = mapping.thrust_zero_below + x * (1.0 - mapping.thrust_zero_below);
  }
  float thrust_axis = static_cast<float>(mapping.thrust_sign * s_thrust);
  if (pwm > 0.0 &&
      mapping.thrust_sign * static_cast<double>(thrust_axis) <= mapping.thrust_zero_below) {
    // Float rounding put a positive PWM on the zero side of the threshold: step one float
    // towards full stick so the pad still reads as "flying".
    thrust_axis = std::nextafter(thrust_axis, static_cast<float>(mapping.thrust_sign));
  }
  axes[mapping.thrust_axis] = thrust_axis;

  buttons[mapping.arm_button] = arm ? 1 : 0;
  buttons[mapping.disarm_button] = disarm ? 1 : 0;
  buttons[mapping.emergency_button] = emergency ? 1 : 0;
  return true;
}

}  // namespace cbf_teleop
