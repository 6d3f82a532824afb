// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
#include <gtest/gtest.h>

#include "cbf_teleop/wrapper/flight/joystick_reader.h"

namespace cbf_teleop {
namespace wrapper {
namespace {

TEST(JoystickReader, AxesFollowTheJoyDriverSigns) {
  EXPECT_FLOAT_EQ(scaleJoystickAxis(-32767, 0.0), 1.0f);  // Linux: up/left negative
  EXPECT_FLOAT_EQ(scaleJoystickAxis(32767, 0.0), -1.0f);
  EXPECT_FLOAT_EQ(scaleJoystickAxis(-32768, 0.0), 1.0f);  // clamped
  EXPECT_FLOAT_EQ(scaleJoystickAxis(0, 0.0), 0.0f);
}

TEST(JoystickReader, DeadzoneIsRescaledAndContinuous) {
  EXPECT_FLOAT_EQ(scaleJoystickAxis(-1000, 0.05), 0.0f);  // 0.03 < 0.05
  EXPECT_NEAR(scaleJoystickAxis(-1700, 0.05), (1700.0 / 32767 - 0.05) / 0.95, 1e-6);
  EXPECT_FLOAT_EQ(scaleJoystickAxis(-32767, 0.05), 1.0f);
}

TEST(JoystickReader, EventsGrowAndUpdateTheState) {
  JoystickState s;
  EXPECT_TRUE(applyJoystickEvent(0x02, 4, -32767, 0.0, &s));
  ASSERT_EQ(s.axes.size(), 5u);
  EXPECT_FLOAT_EQ(s.axes[4], 1.0f);
  EXPECT_FALSE(applyJoystickEvent(0x02, 4, -32767, 0.0, &s));  // unchanged
  EXPECT_TRUE(applyJoystickEvent(0x01, 7, 1, 0.0, &s));
  ASSERT_EQ(s.buttons.size(), 8u);
  EXPECT_EQ(s.buttons[7], 1);
  EXPECT_FALSE(applyJoystickEvent(0x01, 200, 1, 0.0, &s));  // out of range: ignored
  EXPECT_FALSE(applyJoystickEvent(0x04, 1, 1, 0.0, &s));    // unknown type: ignored
}

}  // namespace
}  // namespace wrapper
}  // namespace cbf_teleop
