// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
// joystick_node's rumble without a pad (this machine has none): feedback messages read as joy
// reads them, the FF_RUMBLE effect they make, the event device found beside the joystick device
// in a made-up sysfs, and the throttle that keeps ioctls on the pad to a rate.
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <string>

#include "cbf_teleop/wrapper/flight/force_feedback.h"

namespace cbf_teleop {
namespace wrapper {
namespace {

sensor_msgs::JoyFeedback rumble(std::uint8_t id, float intensity) {
  sensor_msgs::JoyFeedback f;
  f.type = sensor_msgs::JoyFeedback::TYPE_RUMBLE;
  f.id = id;
  f.intensity = intensity;
  return f;
}

TEST(RumbleFromFeedback, AsJoyReadsIt) {
  sensor_msgs::JoyFeedbackArray msg;
  RumbleLevels levels;
  EXPECT_FALSE(rumbleFromFeedback(msg, RumbleLevels{}, &levels));
  sensor_msgs::JoyFeedback led;
  led.type = sensor_msgs::JoyFeedback::TYPE_LED;
  led.intensity = 1.0f;
  msg.array.push_back(led);
  EXPECT_FALSE(rumbleFromFeedback(msg, RumbleLevels{}, &levels));
  msg.array.push_back(rumble(0, 0.5f));
  ASSERT_TRUE(rumbleFromFeedback(msg, RumbleLevels{0.0, 0.25}, &levels));
  EXPECT_DOUBLE_EQ(levels.strong, 0.5);
  EXPECT_DOUBLE_EQ(levels.weak, 0.25);  // kept from before, as joy keeps its effect
  msg.array = {rumble(1, 2.0f), rumble(0, NAN)};
  ASSERT_TRUE(rumbleFromFeedback(msg, levels, &levels));
  EXPECT_DOUBLE_EQ(levels.strong, 0.0);
  EXPECT_DOUBLE_EQ(levels.weak, 1.0);
  msg.array = {rumble(7, -1.0f)};
  ASSERT_TRUE(rumbleFromFeedback(msg, levels, &levels));
  EXPECT_DOUBLE_EQ(levels.weak, 0.0);
}

TEST(RumbleEffect, MagnitudesAndLength) {
  const ff_effect e = rumbleEffect(RumbleLevels{1.0, 0.5}, -1, 1000);
  EXPECT_EQ(e.type, FF_RUMBLE);
  EXPECT_EQ(e.id, -1);
  EXPECT_EQ(e.u.rumble.strong_magnitude, 0xFFFF);
  EXPECT_EQ(e.u.rumble.weak_magnitude, 0x8000);
  EXPECT_EQ(e.replay.length, 1000);
  EXPECT_EQ(e.replay.delay, 0);
  EXPECT_EQ(rumbleEffect(RumbleLevels{}, 3, 1000).id, 3);
  EXPECT_EQ(rumbleEffect(RumbleLevels{}, 3, 1000).u.rumble.strong_magnitude, 0);
}

TEST(EventDeviceOf, FindsTheEventDeviceBesideTheJoystick) {
  std::string root = "/tmp/cbf_sysfs_XXXXXX";
  ASSERT_NE(mkdtemp(&root[0]), nullptr);
  ASSERT_EQ(mkdir((root + "/js0").c_str(), 0755), 0);
  ASSERT_EQ(mkdir((root + "/js0/device").c_str(), 0755), 0);
  ASSERT_EQ(mkdir((root + "/js0/device/input").c_str(), 0755), 0);
  EXPECT_EQ(eventDeviceOf("/dev/input/js0", root), "");
  ASSERT_EQ(mkdir((root + "/js0/device/event17").c_str(), 0755), 0);
  EXPECT_EQ(eventDeviceOf("/dev/input/js0", root), "/dev/input/event17");
  EXPECT_EQ(eventDeviceOf("/dev/input/js1", root), "");
  EXPECT_EQ(eventDeviceOf("/dev/input/mouse0", root), "");
}

TEST(RumbleThrottle, AtMostTheRateTheLatestWinsAStopAtOnce) {
  RumbleThrottle throttle(10.0);
  RumbleLevels out;
  EXPECT_FALSE(throttle.due(0.0, &out));
  throttle.request(RumbleLevels{0.5, 0.5});
  ASSERT_TRUE(throttle.due(0.0, &out));
  EXPECT_DOUBLE_EQ(out.strong, 0.5);
  EXPECT_FALSE(throttle.due(0.01, &out));  // nothing new
  throttle.request(RumbleLevels{0.6, 0.6});
  throttle.request(RumbleLevels{0.7, 0.7});
  EXPECT_FALSE(throttle.due(0.05, &out));  // within 1/10 s
  ASSERT_TRUE(throttle.due(0.1, &out));
  EXPECT_DOUBLE_EQ(out.strong, 0.7);  // the latest
  throttle.request(RumbleLevels{});
  ASSERT_TRUE(throttle.due(0.11, &out));  // a stop does not wait
  EXPECT_TRUE(out.zero());
  throttle.request(RumbleLevels{0.7, 0.7});  // the same level again renews it
  EXPECT_FALSE(throttle.due(0.15, &out));
  EXPECT_TRUE(throttle.due(0.22, &out));
}

TEST(ForceFeedback, ADeviceThatCannotRumbleIsRefused) {
  ForceFeedback ff;
  std::string error;
  EXPECT_FALSE(ff.open("/nonexistent/event0", &error));
  EXPECT_NE(error.find("/nonexistent/event0"), std::string::npos);
  EXPECT_FALSE(ff.open("/dev/null", &error));  // opens, but has no force feedback
  EXPECT_FALSE(ff.isOpen());
  EXPECT_FALSE(ff.play(RumbleLevels{1.0, 1.0}, 1000, &error));
}

}  // namespace
}  // namespace wrapper
}  // namespace cbf_teleop
