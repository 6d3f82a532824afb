// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
// Tests of the by-name reader of serialised ROS 1 messages (message_definition.h): definitions
// as rosbag stores them, checked against the messages roscpp serialises, and corrupt ones.
#include <cbf_teleop/RectifierStatus.h>
#include <geometry_msgs/PoseStamped.h>
#include <gtest/gtest.h>
#include <ros/message_traits.h>
#include <ros/serialization.h>
#include <sensor_msgs/Joy.h>

#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "cbf_teleop/wrapper/replay/message_definition.h"

namespace cbf_teleop {
namespace wrapper {
namespace {

template <typename M>
std::vector<std::uint8_t> serialise(const M& msg) {
  std::vector<std::uint8_t> bytes(ros::serialization::serializationLength(msg));
  ros::serialization::OStream out(bytes.data(), static_cast<std::uint32_t>(bytes.size()));
  ros::serialization::serialize(out, msg);
  return bytes;
}

template <typename M>
MessageDefinition definitionOf() {
  MessageDefinition d;
  std::string why;
  EXPECT_TRUE(d.parse(ros::message_traits::DataType<M>::value(),
                      ros::message_traits::Definition<M>::value(), &why))
      << why;
  return d;
}

TEST(MessageDefinitionTest, ReadsThisBuildsStatusByFieldNameAsRoscppWroteIt) {
  cbf_teleop::RectifierStatus s;
  s.header.seq = 7;
  s.header.stamp = ros::Time(1234, 567);
  s.header.frame_id = "world";
  s.mode = 2;
  s.mode_name = "FAILSAFE";
  s.tick = 4000000000u;
  s.position.y = -0.25;
  s.thrust_pwm = 36123.5;
  s.constraints.resize(3);
  s.constraints[1].name = "box/x_max";
  s.constraints[2].h = 0.5;
  s.link_cmd_subscribers = -3;
  s.link_message_age_s = std::numeric_limits<double>::infinity();
  s.emergency_call = "answered";
  const std::vector<std::uint8_t> bytes = serialise(s);

  FieldReader r(
      definitionOf<cbf_teleop::RectifierStatus>(),
      {"header.stamp", "mode", "tick", "position.y", "thrust_pwm", "link_cmd_subscribers",
       "link_message_age_s", "emergency_call", "no_such_field", "position", "constraints.h"});
  std::string why;
  ASSERT_TRUE(r.read(bytes.data(), bytes.size(), &why)) << why;
  std::uint32_t sec = 0, nsec = 0, u = 0;
  ASSERT_TRUE(r.time(0, &sec, &nsec));
  EXPECT_EQ(sec, 1234u);
  EXPECT_EQ(nsec, 567u);
  ASSERT_TRUE(r.unsignedInteger(1, &u));
  EXPECT_EQ(u, 2u);
  ASSERT_TRUE(r.unsignedInteger(2, &u));
  EXPECT_EQ(u, 4000000000u);
  double d = 0.0;
  ASSERT_TRUE(r.number(3, &d));
  EXPECT_EQ(d, -0.25);
  ASSERT_TRUE(r.number(4, &d));
  EXPECT_EQ(d, 36123.5);
  std::int32_t i = 0;
  ASSERT_TRUE(r.signedInteger(5, &i));
  EXPECT_EQ(i, -3);
  EXPECT_FALSE(r.unsignedInteger(5, &u)) << "a negative value is no uint32";
  ASSERT_TRUE(r.number(6, &d));
  EXPECT_EQ(d, std::numeric_limits<double>::infinity());
  std::string text;
  ASSERT_TRUE(r.text(7, &text));
  EXPECT_EQ(text, "answered");
  EXPECT_FALSE(r.found(8));
  EXPECT_FALSE(r.found(9)) << "a nested message is not a value";
  EXPECT_FALSE(r.found(10)) << "a path through an array is not resolved";
  EXPECT_FALSE(r.number(8, &d));
  EXPECT_FALSE(r.text(3, &text)) << "a number is not text";
}

TEST(MessageDefinitionTest, ReadsOtherStableTypes) {
  sensor_msgs::Joy joy;
  joy.header.seq = 99;
  joy.axes = {0.5f, -1.0f};
  joy.buttons = {0, 1, 0};
  FieldReader j(definitionOf<sensor_msgs::Joy>(), {"header.seq"});
  std::vector<std::uint8_t> bytes = serialise(joy);
  std::string why;
  ASSERT_TRUE(j.read(bytes.data(), bytes.size(), &why)) << why;
  std::uint32_t seq = 0;
  ASSERT_TRUE(j.unsignedInteger(0, &seq));
  EXPECT_EQ(seq, 99u);

  geometry_msgs::PoseStamped pose;
  pose.pose.orientation.w = 1.0;
  pose.pose.position.z = 0.75;
  FieldReader p(definitionOf<geometry_msgs::PoseStamped>(),
                {"pose.position.z", "pose.orientation.w"});
  bytes = serialise(pose);
  ASSERT_TRUE(p.read(bytes.data(), bytes.size(), &why)) << why;
  double z = 0.0, w = 0.0;
  ASSERT_TRUE(p.number(0, &z));
  ASSERT_TRUE(p.number(1, &w));
  EXPECT_EQ(z, 0.75);
  EXPECT_EQ(w, 1.0);
}

TEST(MessageDefinitionTest, BytesThatDoNotFitTheDefinitionAreRefused) {
  cbf_teleop::RectifierStatus s;
  s.constraints.resize(2);
  std::vector<std::uint8_t> bytes = serialise(s);
  FieldReader r(definitionOf<cbf_teleop::RectifierStatus>(), {"tick", "emergency_call"});
  std::string why;
  ASSERT_TRUE(r.read(bytes.data(), bytes.size(), &why)) << why;
  // Cut anywhere: refused.
  for (std::size_t n = 0; n < bytes.size(); n += 7) {
    EXPECT_FALSE(r.read(bytes.data(), n, &why)) << n;
  }
  // A byte too many.
  std::vector<std::uint8_t> longer = bytes;
  longer.push_back(0);
  EXPECT_FALSE(r.read(longer.data(), longer.size(), &why));
  EXPECT_NE(why.find("after the last field"), std::string::npos) << why;
  // A count of 4 billion elements (the constraints array, whose elements hold strings): refused
  // at once, not looped over. The array's count is the 4 bytes after everything before it:
  // find it by serialising with 2 and with 3 constraints.
  cbf_teleop::RectifierStatus t = s;
  t.constraints.resize(3);
  const std::vector<std::uint8_t> three = serialise(t);
  std::size_t at = 0;
  while (at < bytes.size() && bytes[at] == three[at]) ++at;
  ASSERT_LT(at, bytes.size());
  std::vector<std::uint8_t> huge = bytes;
  for (int k = 0; k < 4; ++k) huge[at + k] = 0xff;
  EXPECT_FALSE(r.read(huge.data(), huge.size(), &why));
}

TEST(MessageDefinitionTest, DefinitionsThatCannotBeRightAreRefusedWithWhere) {
  const struct {
    const char* text;
    const char* says;
  } kBad[] = {
      {"uint32 a\nuint32 a\n", "twice"},
      {"float64\n", "not 'type name'"},
      {"float64 a b\n", "not 'type name'"},
      {"Other o\n", "is not defined"},
      {"float64[x] a\n", "bad array length"},
      {"float64[3 a\n", "bad array"},
      {"float64[99999999999] a\n", "array"},
      {"A a\n====\nMSG: pkg/A\nB b\n====\nMSG: pkg/B\nA a\n", "contains itself"},
      {"uint8 x\nRoot r\n", "contains itself"},
      {"uint8 x\n====\nuint8 y\n", "must start with 'MSG: package/Type'"},
      {"uint8 x\n====\n", "without 'MSG:'"},
      {"uint8 x\n====\nMSG: pkg/A\nuint8 a\n====\nMSG: pkg/A\nuint8 a\n", "defined twice"},
      {"A[1048576] a\n====\nMSG: pkg/A\nB[1048576] b\n====\nMSG: pkg/B\nuint64[1048576] c\n",
       "larger than any message"},
  };
  for (const auto& bad : kBad) {
    MessageDefinition d;
    std::string why;
    EXPECT_FALSE(d.parse("pkg/Root", bad.text, &why)) << bad.text;
    EXPECT_NE(why.find(bad.says), std::string::npos) << bad.text << " -> " << why;
    EXPECT_TRUE(d.types().empty());
  }
  // Comments, constants (a string constant may hold '#' and '='), blank lines, aliases.
  MessageDefinition d;
  std::string why;
  ASSERT_TRUE(d.parse("pkg/Root",
                      "# a comment\n  byte b   # trailing\nstring S=x # not = a comment\n\n"
                      "char c\nHeader h\n=====\nMSG: std_msgs/Header\nuint32 seq\ntime stamp\n"
                      "string frame_id\n",
                      &why))
      << why;
  ASSERT_EQ(d.types().size(), 2u);
  ASSERT_EQ(d.types()[0].fields.size(), 3u);
  EXPECT_EQ(d.types()[0].fields[0].type, FieldType::kInt8);
  EXPECT_EQ(d.types()[0].fields[1].type, FieldType::kUint8);
  EXPECT_EQ(d.find("h.stamp")->type, FieldType::kTime);
  EXPECT_FALSE(d.types()[0].fixed_size);
  EXPECT_EQ(d.types()[0].min_size, 1u + 1u + 4u + 8u + 4u);
}

TEST(MessageDefinitionTest, AnEmptyMessageArrayOfFourBillionIsSkippedAtOnce) {
  // Elements of zero bytes: the count alone says where the next field is.
  MessageDefinition d;
  std::string why;
  ASSERT_TRUE(d.parse("pkg/Root", "Empty[] many\nuint8 after\n====\nMSG: pkg/Empty\n", &why))
      << why;
  FieldReader r(d, {"after"});
  const std::vector<std::uint8_t> bytes = {0xff, 0xff, 0xff, 0xff, 42};
  ASSERT_TRUE(r.read(bytes.data(), bytes.size(), &why)) << why;
  std::uint32_t after = 0;
  ASSERT_TRUE(r.unsignedInteger(0, &after));
  EXPECT_EQ(after, 42u);
}

}  // namespace
}  // namespace wrapper
}  // namespace cbf_teleop
