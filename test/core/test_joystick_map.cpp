// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
#include "cbf_teleop/core/joystick_map.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <string>
#include <vector>

namespace cbf_teleop {
namespace {

constexpr double kDeg = M_PI / 180.0;
constexpr int kXboxAxes = 8;      // xpad: LX LY LT RX RY RT DPadX DPadY
constexpr int kXboxButtons = 11;  // xpad: A B X Y LB RB Back Start Guide LS RS
constexpr int kF310Axes = 6;      // D mode: LX LY RX RY DPadX DPadY
constexpr int kF310Buttons = 12;  // D mode: X A B Y LB RB LT RT Back Start LS RS

struct Pad {
  std::vector<float> axes;
  std::vector<std::int32_t> buttons;
  Pad(int num_axes, int num_buttons) : axes(num_axes, 0.0f), buttons(num_buttons, 0) {}
  JoystickReading read(const JoystickMapping& m) const { return mapJoystick(m, axes, buttons); }
};

// crazyflie_demo's quadrotor_teleop with xbox360.launch, typed in from the launch file
// (cmd_vel field = axes[param - 1] * max), then crazyflie_server's thrust clamp and the DESIGN.md
// cmd_vel table (linear.x = pitch deg, linear.y = roll deg, angular.z = -yaw rate deg/s).
CrazyflieCommand crazyflieDemoXbox360(const std::vector<float>& axes) {
  const double linear_x = axes[5 - 1] * 30.0;
  const double linear_y = axes[4 - 1] * -30.0;
  const double linear_z = axes[2 - 1] * 60000.0;
  const double angular_z = axes[1 - 1] * -200.0;
  CrazyflieCommand c;
  c.pitch_rad = linear_x * kDeg;
  c.roll_rad = linear_y * kDeg;
  c.thrust_pwm = std::min(std::max(linear_z, 0.0), 60000.0);
  c.yaw_rate_radps = -angular_z * kDeg;
  return c;
}

TEST(JoystickMapping, ShippedMappingsAreValid) {
  EXPECT_TRUE(xbox360Mapping().validate().empty());
  EXPECT_TRUE(f310DirectInputMapping().validate().empty());
  EXPECT_EQ(xbox360Mapping().requiredAxes(), 5);
  EXPECT_EQ(xbox360Mapping().requiredButtons(), 8);
  EXPECT_EQ(f310DirectInputMapping().requiredAxes(), 4);
  EXPECT_EQ(f310DirectInputMapping().requiredButtons(), 10);
}

TEST(JoystickMapping, ZeroStructFailsWithEveryKey) {
  const std::vector<std::string> errors = JoystickMapping{}.validate();
  for (const char* key :
       {"roll_axis", "roll_sign", "pitch_axis", "pitch_sign", "yaw_rate_axis", "yaw_rate_sign",
        "thrust_axis", "thrust_sign", "max_roll_deg", "max_pitch_deg", "max_yaw_rate_dps",
        "thrust_pwm_max", "arm_button", "disarm_button", "emergency_button"}) {
    const bool found = std::any_of(errors.begin(), errors.end(), [&](const std::string& e) {
      return e.rfind(std::string(key) + ": ", 0) == 0;
    });
    EXPECT_TRUE(found) << key;
  }
}

TEST(JoystickMapping, RejectsBadValues) {
  const auto has = [](const JoystickMapping& m, const std::string& key) {
    const std::vector<std::string> errors = m.validate();
    return std::any_of(errors.begin(), errors.end(),
                       [&](const std::string& e) { return e.rfind(key + ": ", 0) == 0; });
  };
  JoystickMapping m = xbox360Mapping();
  m.pitch_axis = m.roll_axis;
  EXPECT_TRUE(has(m, "roll_axis"));
  m = xbox360Mapping();
  m.disarm_button = m.arm_button;
  EXPECT_TRUE(has(m, "arm_button"));
  m = xbox360Mapping();
  m.yaw_rate_sign = 2;
  EXPECT_TRUE(has(m, "yaw_rate_sign"));
  m = xbox360Mapping();
  m.max_roll_rad = 61.0 * kDeg;
  EXPECT_TRUE(has(m, "max_roll_deg"));
  m = xbox360Mapping();
  m.deadzone = std::numeric_limits<double>::quiet_NaN();
  EXPECT_TRUE(has(m, "deadzone"));
  m = xbox360Mapping();
  m.thrust_zero_below = 1.0;
  EXPECT_TRUE(has(m, "thrust_zero_below"));
  m = xbox360Mapping();
  m.thrust_pwm_min_flying = 70000.0;
  EXPECT_TRUE(has(m, "thrust_pwm_min_flying"));
  m = xbox360Mapping();
  m.thrust_exponent = 0.0;
  EXPECT_TRUE(has(m, "thrust_exponent"));
}

TEST(Xbox360Mapping, RightStickRightIsPositiveRoll) {
  Pad pad(kXboxAxes, kXboxButtons);
  pad.axes[3] = -1.0f;  // Linux joy: right = -1
  JoystickReading r = pad.read(xbox360Mapping());
  ASSERT_TRUE(r.valid);
  EXPECT_NEAR(r.pilot.roll_rad, 30.0 * kDeg, 1e-12);
  EXPECT_EQ(r.pilot.pitch_rad, 0.0);
  EXPECT_EQ(r.pilot.yaw_rate_radps, 0.0);
  pad.axes[3] = 0.5f;
  r = pad.read(xbox360Mapping());
  EXPECT_NEAR(r.pilot.roll_rad, -15.0 * kDeg, 1e-12);
}

TEST(Xbox360Mapping, RightStickUpIsPositivePitch) {
  Pad pad(kXboxAxes, kXboxButtons);
  pad.axes[4] = 1.0f;
  JoystickReading r = pad.read(xbox360Mapping());
  ASSERT_TRUE(r.valid);
  EXPECT_NEAR(r.pilot.pitch_rad, 30.0 * kDeg, 1e-12);
  EXPECT_EQ(r.pilot.roll_rad, 0.0);
  pad.axes[4] = -0.25f;
  EXPECT_NEAR(pad.read(xbox360Mapping()).pilot.pitch_rad, -7.5 * kDeg, 1e-12);
}

TEST(Xbox360Mapping, LeftStickLeftIsPositiveYawRate) {
  Pad pad(kXboxAxes, kXboxButtons);
  pad.axes[0] = 1.0f;  // Linux joy: left = +1
  JoystickReading r = pad.read(xbox360Mapping());
  ASSERT_TRUE(r.valid);
  EXPECT_NEAR(r.pilot.yaw_rate_radps, 200.0 * kDeg, 1e-12);
  pad.axes[0] = -1.0f;
  EXPECT_NEAR(pad.read(xbox360Mapping()).pilot.yaw_rate_radps, -200.0 * kDeg, 1e-12);
}

TEST(Xbox360Mapping, ThrustLowerHalfIsZeroFullUpIs60000) {
  Pad pad(kXboxAxes, kXboxButtons);
  for (float v : {-1.0f, -0.5f, -0.01f, 0.0f}) {
    pad.axes[1] = v;
    const JoystickReading r = pad.read(xbox360Mapping());
    ASSERT_TRUE(r.valid);
    EXPECT_EQ(r.pilot.thrust_pwm, 0.0) << v;
    EXPECT_TRUE(r.thrust_stick_low) << v;
  }
  pad.axes[1] = 0.5f;
  JoystickReading r = pad.read(xbox360Mapping());
  EXPECT_NEAR(r.pilot.thrust_pwm, 30000.0, 1e-9);
  EXPECT_FALSE(r.thrust_stick_low);
  pad.axes[1] = 1.0f;
  r = pad.read(xbox360Mapping());
  EXPECT_EQ(r.pilot.thrust_pwm, 60000.0);
}

TEST(Xbox360Mapping, ButtonsStartBackB) {
  const JoystickMapping m = xbox360Mapping();
  for (int b = 0; b < kXboxButtons; ++b) {
    Pad pad(kXboxAxes, kXboxButtons);
    pad.buttons[b] = 1;
    const JoystickReading r = pad.read(m);
    ASSERT_TRUE(r.valid);
    EXPECT_EQ(r.arm, b == 7) << b;
    EXPECT_EQ(r.disarm, b == 6) << b;
    EXPECT_EQ(r.emergency, b == 1) << b;
  }
}

TEST(Xbox360Mapping, MatchesCrazyflieDemoOnRandomSticks) {
  std::mt19937 rng(20260401);
  std::uniform_real_distribution<float> axis(-1.0f, 1.0f);
  for (int i = 0; i < 2000; ++i) {
    Pad pad(kXboxAxes, kXboxButtons);
    for (float& a : pad.axes) a = axis(rng);
    const JoystickReading r = pad.read(xbox360Mapping());
    ASSERT_TRUE(r.valid);
    const CrazyflieCommand ref = crazyflieDemoXbox360(pad.axes);
    EXPECT_NEAR(r.pilot.roll_rad, ref.roll_rad, 1e-12);
    EXPECT_NEAR(r.pilot.pitch_rad, ref.pitch_rad, 1e-12);
    EXPECT_NEAR(r.pilot.yaw_rate_radps, ref.yaw_rate_radps, 1e-12);
    EXPECT_NEAR(r.pilot.thrust_pwm, ref.thrust_pwm, 1e-8);
  }
}

// The F310 in D mode puts the right stick on axes 2/3 and has no trigger axes; the same physical
// stick motions must give the same command as the Xbox layout.
TEST(F310DirectInputMapping, SamePhysicalSticksAsXbox) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> axis(-1.0f, 1.0f);
  for (int i = 0; i < 500; ++i) {
    const float lx = axis(rng), ly = axis(rng), rx = axis(rng), ry = axis(rng);
    Pad xbox(kXboxAxes, kXboxButtons);
    xbox.axes = {lx, ly, axis(rng), rx, ry, axis(rng), 0.0f, 0.0f};
    Pad f310(kF310Axes, kF310Buttons);
    f310.axes = {lx, ly, rx, ry, 0.0f, 0.0f};
    const JoystickReading a = xbox.read(xbox360Mapping());
    const JoystickReading b = f310.read(f310DirectInputMapping());
    ASSERT_TRUE(a.valid && b.valid);
    EXPECT_EQ(a.pilot.roll_rad, b.pilot.roll_rad);
    EXPECT_EQ(a.pilot.pitch_rad, b.pilot.pitch_rad);
    EXPECT_EQ(a.pilot.yaw_rate_radps, b.pilot.yaw_rate_radps);
    EXPECT_EQ(a.pilot.thrust_pwm, b.pilot.thrust_pwm);
  }
  Pad pad(kF310Axes, kF310Buttons);
  pad.axes[2] = -1.0f;  // right stick right
  pad.axes[3] = 1.0f;   // right stick up
  pad.axes[0] = 1.0f;   // left stick left
  pad.axes[1] = 1.0f;   // left stick up
  const JoystickReading r = pad.read(f310DirectInputMapping());
  EXPECT_NEAR(r.pilot.roll_rad, 30.0 * kDeg, 1e-12);
  EXPECT_NEAR(r.pilot.pitch_rad, 30.0 * kDeg, 1e-12);
  EXPECT_NEAR(r.pilot.yaw_rate_radps, 200.0 * kDeg, 1e-12);
  EXPECT_EQ(r.pilot.thrust_pwm, 60000.0);
}

TEST(F310DirectInputMapping, ButtonsStartBackB) {
  for (int b = 0; b < kF310Buttons; ++b) {
    Pad pad(kF310Axes, kF310Buttons);
    pad.buttons[b] = 1;
    const JoystickReading r = pad.read(f310DirectInputMapping());
    ASSERT_TRUE(r.valid);
    EXPECT_EQ(r.arm, b == 9) << b;
    EXPECT_EQ(r.disarm, b == 8) << b;
    EXPECT_EQ(r.emergency, b == 2) << b;
  }
}

JoystickMapping deadzoneMapping(double deadzone) {
  JoystickMapping m = xbox360Mapping();
  m.deadzone = deadzone;
  return m;
}

TEST(JoystickDeadzone, ZeroInsideContinuousAtEdgeFullAtEnd) {
  const double d = 0.125;  // exact in float, so the edge itself can be tested
  const JoystickMapping m = deadzoneMapping(d);
  Pad pad(kXboxAxes, kXboxButtons);
  pad.axes[4] = 0.12f;
  EXPECT_EQ(pad.read(m).pilot.pitch_rad, 0.0);
  pad.axes[4] = -0.125f;
  EXPECT_EQ(pad.read(m).pilot.pitch_rad, 0.0);
  pad.axes[4] = 1.0f;
  EXPECT_NEAR(pad.read(m).pilot.pitch_rad, 30.0 * kDeg, 1e-12);
  pad.axes[4] = -1.0f;
  EXPECT_NEAR(pad.read(m).pilot.pitch_rad, -30.0 * kDeg, 1e-12);
  pad.axes[4] = 0.5625f;  // halfway between the edge and full stick
  EXPECT_NEAR(pad.read(m).pilot.pitch_rad, 15.0 * kDeg, 1e-6);

  // Lipschitz with constant max/(1 - d) over a fine sweep: no jump at the deadzone edge.
  for (int axis : {0, 3, 4}) {
    const double full = axis == 0 ? 200.0 * kDeg : 30.0 * kDeg;
    const double l = full / (1.0 - d);
    double previous = 0.0;
    double previous_s = -1.0;
    bool first = true;
    for (int i = 0; i <= 20000; ++i) {
      const float s = static_cast<float>(-1.0 + i * 1e-4);
      Pad p(kXboxAxes, kXboxButtons);
      p.axes[axis] = s;
      const JoystickReading r = p.read(m);
      const double out = axis == 0   ? r.pilot.yaw_rate_radps
                         : axis == 3 ? r.pilot.roll_rad
                                     : r.pilot.pitch_rad;
      if (!first) {
        EXPECT_LE(std::fabs(out - previous), l * std::fabs(s - previous_s) + 1e-9)
            << "axis " << axis << " s " << s;
      }
      first = false;
      previous = out;
      previous_s = s;
    }
  }
}

TEST(JoystickThrustCurve, ThresholdMinFlyingAndExponent) {
  JoystickMapping m = xbox360Mapping();
  m.thrust_zero_below = 0.25;  // exact in float
  m.thrust_pwm_min_flying = 20000.0;
  m.thrust_exponent = 2.0;
  ASSERT_TRUE(m.validate().empty());
  Pad pad(kXboxAxes, kXboxButtons);
  pad.axes[1] = 0.25f;
  EXPECT_EQ(pad.read(m).pilot.thrust_pwm, 0.0);
  pad.axes[1] = 0.24f;
  EXPECT_TRUE(pad.read(m).thrust_stick_low);
  pad.axes[1] = 0.2501f;
  EXPECT_NEAR(pad.read(m).pilot.thrust_pwm, 20000.0, 1.0);
  EXPECT_FALSE(pad.read(m).thrust_stick_low);
  pad.axes[1] = 0.625f;  // x = 0.5, x^2 = 0.25
  EXPECT_NEAR(pad.read(m).pilot.thrust_pwm, 30000.0, 0.01);
  pad.axes[1] = 1.0f;
  EXPECT_EQ(pad.read(m).pilot.thrust_pwm, 60000.0);
}

TEST(JoystickErrors, TooFewAxes) {
  Pad pad(4, kXboxButtons);  // the Xbox mapping needs 5
  pad.buttons[7] = 1;
  const JoystickReading r = pad.read(xbox360Mapping());
  EXPECT_FALSE(r.valid);
  EXPECT_EQ(r.error, JoystickError::kTooFewAxes);
  EXPECT_STRNE(r.message, "");
  EXPECT_TRUE(r.arm);  // buttons are read even so (the supervisor never arms on this one)
  EXPECT_EQ(r.pilot.thrust_pwm, 0.0);
  EXPECT_EQ(mapJoystick(xbox360Mapping(), nullptr, 0, pad.buttons.data(), kXboxButtons).error,
            JoystickError::kTooFewAxes);
}

TEST(JoystickErrors, TooFewButtons) {
  Pad pad(kXboxAxes, 7);  // Start is index 7
  pad.buttons[1] = 1;     // B: inside the short array, so still read
  pad.buttons[6] = 1;     // Back
  const JoystickReading r = pad.read(xbox360Mapping());
  EXPECT_FALSE(r.valid);
  EXPECT_EQ(r.error, JoystickError::kTooFewButtons);
  EXPECT_TRUE(r.emergency);
  EXPECT_TRUE(r.disarm);
  EXPECT_FALSE(r.arm);  // not in the array
  EXPECT_EQ(r.pilot.thrust_pwm, 0.0);
  EXPECT_EQ(mapJoystick(xbox360Mapping(), pad.axes.data(), kXboxAxes, nullptr, 0).error,
            JoystickError::kTooFewButtons);
}

TEST(JoystickErrors, NonFiniteMappedAxisRejectedUnmappedIgnored) {
  for (float bad : {std::numeric_limits<float>::quiet_NaN(), std::numeric_limits<float>::infinity(),
                    -std::numeric_limits<float>::infinity()}) {
    for (int axis : {0, 1, 3, 4}) {
      Pad pad(kXboxAxes, kXboxButtons);
      pad.axes[1] = 1.0f;
      pad.buttons[1] = 1;
      pad.axes[axis] = bad;
      const JoystickReading r = pad.read(xbox360Mapping());
      EXPECT_FALSE(r.valid);
      EXPECT_EQ(r.error, JoystickError::kNonFiniteAxis);
      EXPECT_EQ(r.error_index, axis);
      EXPECT_TRUE(r.emergency);  // B is not dropped with the sticks
      EXPECT_EQ(r.pilot.thrust_pwm, 0.0);
    }
    Pad pad(kXboxAxes, kXboxButtons);
    pad.axes[2] = bad;  // LT: not mapped
    EXPECT_TRUE(pad.read(xbox360Mapping()).valid);
  }
}

// An index of 2147483647 overflowed 1 + max(index) in requiredAxes(), so the
// length check passed and mapJoystick() read 8 GB past the array (a segfault at the first
// message). validate() bounds the indices, and nothing is read out of bounds even without it.
TEST(JoystickErrors, HugeOrNegativeIndicesNeverReadOutOfBounds) {
  const auto has = [](const JoystickMapping& m, const std::string& key) {
    const std::vector<std::string> errors = m.validate();
    return std::any_of(errors.begin(), errors.end(),
                       [&](const std::string& e) { return e.rfind(key + ": ", 0) == 0; });
  };
  const int kIntMax = std::numeric_limits<int>::max();
  for (int index : {kIntMax, kIntMax - 1, kMaxJoystickIndex + 1, -1, -kIntMax - 1}) {
    JoystickMapping axis = xbox360Mapping();
    axis.roll_axis = index;
    EXPECT_TRUE(has(axis, "roll_axis")) << index;
    JoystickMapping button = xbox360Mapping();
    button.emergency_button = index;
    EXPECT_TRUE(has(button, "emergency_button")) << index;
    if (index >= 0) {
      EXPECT_GE(axis.requiredAxes(), index) << index;  // no overflow to a negative count
      EXPECT_GE(button.requiredButtons(), index) << index;
    }
    Pad pad(kXboxAxes, kXboxButtons);
    pad.buttons[1] = 1;
    const JoystickReading a = pad.read(axis);
    EXPECT_FALSE(a.valid) << index;
    EXPECT_EQ(a.error, JoystickError::kTooFewAxes) << index;
    const JoystickReading b = pad.read(button);
    EXPECT_FALSE(b.valid) << index;
    EXPECT_EQ(b.error, JoystickError::kTooFewButtons) << index;
    EXPECT_FALSE(b.emergency) << index;  // its index is outside the array: not pressed
  }
  JoystickMapping largest = xbox360Mapping();
  largest.emergency_button = kMaxJoystickIndex;
  EXPECT_TRUE(largest.validate().empty());
  EXPECT_EQ(largest.requiredButtons(), kMaxJoystickIndex + 1);
}

TEST(JoystickErrors, OutOfRangeRejectedWithinToleranceClamped) {
  Pad pad(kXboxAxes, kXboxButtons);
  pad.axes[4] = 1.04f;
  JoystickReading r = pad.read(xbox360Mapping());
  ASSERT_TRUE(r.valid);
  EXPECT_NEAR(r.pilot.pitch_rad, 30.0 * kDeg, 1e-12);
  pad.axes[4] = -1.049f;
  r = pad.read(xbox360Mapping());
  ASSERT_TRUE(r.valid);
  EXPECT_NEAR(r.pilot.pitch_rad, -30.0 * kDeg, 1e-12);
  pad.axes[1] = 1.05f;
  pad.axes[4] = 0.0f;
  EXPECT_EQ(pad.read(xbox360Mapping()).pilot.thrust_pwm, 60000.0);
  for (float bad : {1.06f, -1.06f, 2.0f, -40000.0f}) {
    Pad p(kXboxAxes, kXboxButtons);
    p.axes[3] = bad;
    r = p.read(xbox360Mapping());
    EXPECT_FALSE(r.valid) << bad;
    EXPECT_EQ(r.error, JoystickError::kAxisOutOfRange);
    EXPECT_EQ(r.error_index, 3);
  }
}

JoystickMapping oddMapping() {
  JoystickMapping m;
  m.roll_axis = 5;
  m.roll_sign = 1;
  m.pitch_axis = 0;
  m.pitch_sign = -1;
  m.yaw_rate_axis = 2;
  m.yaw_rate_sign = -1;
  m.thrust_axis = 3;
  m.thrust_sign = -1;
  m.max_roll_rad = 20.0 * kDeg;
  m.max_pitch_rad = 25.0 * kDeg;
  m.max_yaw_rate_radps = 90.0 * kDeg;
  m.deadzone = 0.15;
  m.thrust_zero_below = -0.3;
  m.thrust_pwm_min_flying = 12000.0;
  m.thrust_pwm_max = 55000.0;
  m.thrust_exponent = 1.7;
  m.arm_button = 3;
  m.disarm_button = 0;
  m.emergency_button = 4;
  return m;
}

TEST(JoystickEncode, RoundTripRandomCommands) {
  std::mt19937 rng(1234);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  std::bernoulli_distribution coin(0.5);
  for (const JoystickMapping& m : {xbox360Mapping(), f310DirectInputMapping(), oddMapping()}) {
    ASSERT_TRUE(m.validate().empty());
    for (int i = 0; i < 3000; ++i) {
      CrazyflieCommand c;
      c.roll_rad = unit(rng) * m.max_roll_rad;
      c.pitch_rad = unit(rng) * m.max_pitch_rad;
      c.yaw_rate_radps = unit(rng) * m.max_yaw_rate_radps;
      const double u = 0.5 * (unit(rng) + 1.0);
      c.thrust_pwm =
          i % 10 == 0 ? 0.0
                      : m.thrust_pwm_min_flying + u * (m.thrust_pwm_max - m.thrust_pwm_min_flying);
      if (i % 50 == 1) c.roll_rad = 0.0;
      const bool arm = coin(rng), disarm = coin(rng), emergency = coin(rng);
      std::array<float, 12> axes;
      axes.fill(7.0f);
      std::array<std::int32_t, 12> buttons;
      buttons.fill(7);
      ASSERT_TRUE(
          encodeJoystick(m, c, arm, disarm, emergency, axes.data(), 12, buttons.data(), 12));
      for (float a : axes) {
        EXPECT_GE(a, -1.0f);
        EXPECT_LE(a, 1.0f);
      }
      const JoystickReading r = mapJoystick(m, axes.data(), 12, buttons.data(), 12);
      ASSERT_TRUE(r.valid);
      // Float axes: 2^-24 relative resolution of a full-scale value.
      EXPECT_NEAR(r.pilot.roll_rad, c.roll_rad, 1e-6);
      EXPECT_NEAR(r.pilot.pitch_rad, c.pitch_rad, 1e-6);
      EXPECT_NEAR(r.pilot.yaw_rate_radps, c.yaw_rate_radps, 1e-6);
      EXPECT_NEAR(r.pilot.thrust_pwm, c.thrust_pwm, 0.05);
      EXPECT_EQ(r.thrust_stick_low, c.thrust_pwm == 0.0);
      EXPECT_EQ(r.arm, arm);
      EXPECT_EQ(r.disarm, disarm);
      EXPECT_EQ(r.emergency, emergency);
    }
  }
}

TEST(JoystickEncode, ClampsAndZerosOtherChannels) {
  const JoystickMapping m = xbox360Mapping();
  std::array<float, kXboxAxes> axes;
  axes.fill(0.3f);
  std::array<std::int32_t, kXboxButtons> buttons;
  buttons.fill(1);
  CrazyflieCommand c{2.0, -2.0, std::numeric_limits<double>::quiet_NaN(), 1e9};
  ASSERT_TRUE(encodeJoystick(m, c, false, false, false, axes.data(), kXboxAxes, buttons.data(),
                             kXboxButtons));
  EXPECT_EQ(axes[2], 0.0f);
  EXPECT_EQ(axes[5], 0.0f);
  for (std::int32_t b : buttons) EXPECT_EQ(b, 0);
  const JoystickReading r = mapJoystick(m, axes.data(), kXboxAxes, buttons.data(), kXboxButtons);
  ASSERT_TRUE(r.valid);
  EXPECT_NEAR(r.pilot.roll_rad, 30.0 * kDeg, 1e-7);
  EXPECT_NEAR(r.pilot.pitch_rad, -30.0 * kDeg, 1e-7);
  EXPECT_EQ(r.pilot.yaw_rate_radps, 0.0);
  EXPECT_EQ(r.pilot.thrust_pwm, 60000.0);
  // A PWM below the flying minimum still reads as flying.
  JoystickMapping odd = oddMapping();
  c = CrazyflieCommand{0.0, 0.0, 0.0, 1.0};
  std::array<float, 6> a6;
  std::array<std::int32_t, 5> b5;
  ASSERT_TRUE(encodeJoystick(odd, c, false, false, false, a6.data(), 6, b5.data(), 5));
  const JoystickReading low = mapJoystick(odd, a6.data(), 6, b5.data(), 5);
  EXPECT_FALSE(low.thrust_stick_low);
  EXPECT_NEAR(low.pilot.thrust_pwm, odd.thrust_pwm_min_flying, 1.0);
}

TEST(JoystickEncode, RefusesShortArrays) {
  const JoystickMapping m = xbox360Mapping();
  std::array<float, kXboxAxes> axes;
  axes.fill(0.5f);
  std::array<std::int32_t, kXboxButtons> buttons;
  buttons.fill(1);
  EXPECT_FALSE(encodeJoystick(m, CrazyflieCommand{}, true, false, false, axes.data(), 4,
                              buttons.data(), kXboxButtons));
  EXPECT_FALSE(encodeJoystick(m, CrazyflieCommand{}, true, false, false, axes.data(), kXboxAxes,
                              buttons.data(), 7));
  EXPECT_EQ(axes[0], 0.5f);  // nothing written
  EXPECT_EQ(buttons[0], 1);
}

}  // namespace
}  // namespace cbf_teleop
