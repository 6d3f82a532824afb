// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
// MessageBytesCheck: recorded messages of the types the replay instantiates fit them, and one
// whose array count is corrupt is refused before roscpp allocates what the count claims.
#include "cbf_teleop/wrapper/replay/checked_message.h"

#include <geometry_msgs/PoseStamped.h>
#include <geometry_msgs/Twist.h>
#include <gtest/gtest.h>
#include <nav_msgs/Odometry.h>
#include <ros/time.h>
#include <rosbag/bag.h>
#include <rosbag/view.h>
#include <sensor_msgs/Joy.h>
#include <std_msgs/String.h>
#include <unistd.h>

#include <cstdint>
#include <cstring>
#include <fstream>
#include <iterator>
#include <string>

namespace cbf_teleop {
namespace wrapper {
namespace {

template <typename M>
void expectDefinitionParses() {
  MessageDefinition d;
  std::string why;
  EXPECT_TRUE(d.parse(ros::message_traits::DataType<M>::value(),
                      ros::message_traits::Definition<M>::value(), &why))
      << ros::message_traits::DataType<M>::value() << ": " << why;
}

TEST(MessageBytesCheck, TheDefinitionOfEveryTypeTheReplayReadsParses) {
  expectDefinitionParses<geometry_msgs::PoseStamped>();
  expectDefinitionParses<sensor_msgs::Joy>();
  expectDefinitionParses<std_msgs::String>();
  expectDefinitionParses<geometry_msgs::Twist>();
  expectDefinitionParses<nav_msgs::Odometry>();
}

std::string bagPath(const std::string& name) {
  return testing::TempDir() + "checked_message_" + std::to_string(::getpid()) + "_" + name;
}

sensor_msgs::Joy joyWithFrame() {
  sensor_msgs::Joy joy;
  joy.header.frame_id = "joy_frame_marker";
  joy.axes.assign(8, 0.5f);
  joy.buttons.assign(11, 1);
  return joy;
}

TEST(MessageBytesCheck, RecordedMessagesFitAndACorruptArrayCountDoesNot) {
  ros::Time::init();
  const std::string good = bagPath("good.bag");
  {
    rosbag::Bag bag(good, rosbag::bagmode::Write);
    const ros::Time t(1000.0);
    geometry_msgs::PoseStamped pose;
    pose.header.frame_id = "world";
    bag.write("/pose", t, pose);
    bag.write("/joy", t, joyWithFrame());
    std_msgs::String text;
    text.data = "rectifier: {}";
    bag.write("/config", t, text);
    bag.write("/cmd_vel", t, geometry_msgs::Twist());
    nav_msgs::Odometry odom;
    odom.child_frame_id = "body";
    bag.write("/truth", t, odom);
  }
  MessageBytesCheck<geometry_msgs::PoseStamped> pose;
  MessageBytesCheck<sensor_msgs::Joy> joy;
  MessageBytesCheck<std_msgs::String> config;
  MessageBytesCheck<geometry_msgs::Twist> cmd;
  MessageBytesCheck<nav_msgs::Odometry> truth;
  {
    rosbag::Bag bag(good, rosbag::bagmode::Read);
    int seen = 0;
    for (const rosbag::MessageInstance& m : rosbag::View(bag)) {
      std::string why;
      const std::string& topic = m.getTopic();
      const bool fits = topic == "/pose"      ? pose.fits(m, &why)
                        : topic == "/joy"     ? joy.fits(m, &why)
                        : topic == "/config"  ? config.fits(m, &why)
                        : topic == "/cmd_vel" ? cmd.fits(m, &why)
                                              : truth.fits(m, &why);
      EXPECT_TRUE(fits) << topic << ": " << why;
      // A message of another type is left to instantiate(), which returns null for it.
      if (topic == "/pose") EXPECT_TRUE(joy.fits(m, &why)) << why;
      ++seen;
    }
    EXPECT_EQ(seen, 5);
  }

  // The Joy's axes count (right after its frame id) claiming 2^30 floats.
  std::ifstream in(good, std::ios::binary);
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::size_t frame = bytes.find("joy_frame_marker");
  ASSERT_NE(frame, std::string::npos);
  const std::uint32_t huge = 1u << 30;
  std::memcpy(&bytes[frame + std::strlen("joy_frame_marker")], &huge, 4);
  const std::string bad = bagPath("bad.bag");
  std::ofstream(bad, std::ios::binary) << bytes;
  rosbag::Bag bag(bad, rosbag::bagmode::Read);
  for (const rosbag::MessageInstance& m : rosbag::View(bag, rosbag::TopicQuery("/joy"))) {
    std::string why;
    EXPECT_FALSE(joy.fits(m, &why));
    EXPECT_FALSE(why.empty());
  }
}

}  // namespace
}  // namespace wrapper
}  // namespace cbf_teleop
