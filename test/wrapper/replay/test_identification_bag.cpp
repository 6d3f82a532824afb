// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
// identify_vehicle's bag path: a simulated flight written to a bag as a real one is recorded
// (mocap poses stamped at arrival, cmd_vel by bag time), read back and identified.
#include "cbf_teleop/wrapper/replay/identification_bag.h"

#include <geometry_msgs/PoseStamped.h>
#include <geometry_msgs/Twist.h>
#include <gtest/gtest.h>
#include <ros/time.h>
#include <rosbag/bag.h>
#include <unistd.h>

#include <cstdio>
#include <string>

#include "cbf_teleop/wrapper/flight/conversions.h"
#include "identification_flight.h"
#include "mocap_pose_msg.h"

namespace cbf_teleop {
namespace wrapper {
namespace {

constexpr double kLatency_s = 0.01;  // QuadrotorSim's mocap latency (crazyflie2SimParams)

std::string writeBag(const test::SimFlight& f) {
  const std::string path = testing::TempDir() + "identify_" + std::to_string(::getpid()) + ".bag";
  rosbag::Bag bag(path, rosbag::bagmode::Write);
  const double t0 = 1000.0;  // bags hold no time 0
  for (const TimedPose& p : f.poses) {
    // Stamped at arrival, as vrpn_client_ros does.
    const geometry_msgs::PoseStamped msg =
        test::mocapPoseMsg(ros::Time(t0 + p.t_s + kLatency_s), p.position_m, p.orientation);
    bag.write("/vrpn_client_node/crazyflie/pose", msg.header.stamp, msg);
  }
  for (const TimedCommand& c : f.commands) {
    bag.write("/crazyflie/cmd_vel", ros::Time(t0 + c.t_s), toTwist(c.command));
  }
  bag.close();
  return path;
}

TEST(IdentificationBag, RecoversMassAndAttitudeLagFromARecordedFlight) {
  ros::Time::init();
  const double true_mass_kg = 1.15 * test::kConfiguredMass_kg;
  const std::string path = writeBag(test::flySim(true_mass_kg, 14.0));
  IdentificationBagOptions options;
  options.pose_topic = "/vrpn_client_node/crazyflie/pose";
  options.cmd_topic = "/crazyflie/cmd_vel";
  options.pose_latency_s = kLatency_s;
  std::vector<TimedPose> poses;
  std::vector<TimedCommand> commands;
  std::string error;
  ASSERT_TRUE(readIdentificationBag(path, options, &poses, &commands, &error)) << error;
  const IdentificationParams params = test::identificationParams();
  const HoverFit hover = identifyHover(poses, commands, params);
  const AttitudeFit attitude = identifyAttitude(poses, commands, params);
  ASSERT_TRUE(hover.ok) << hover.message;
  ASSERT_TRUE(attitude.ok) << attitude.message;
  EXPECT_NEAR(hover.mass_kg, true_mass_kg, 0.03 * true_mass_kg);
  const double t63 = test::simRiseTime63(true_mass_kg);
  EXPECT_NEAR(attitude.time_constant_s, t63, 0.15 * t63);

  const std::string lines = vehicleFileLines(hover, attitude, params);
  char mass[64];
  std::snprintf(mass, sizeof(mass), "  mass_kg: %.4f", hover.mass_kg);
  EXPECT_NE(lines.find(mass), std::string::npos) << lines;
  EXPECT_NE(lines.find("  attitude_time_constant_s: 0."), std::string::npos) << lines;
  EXPECT_EQ(lines.rfind("vehicle:\n", 0), 0u) << lines;

  // Without the latency shift, the lag the fit sees is longer by about the latency.
  options.pose_latency_s = 0.0;
  ASSERT_TRUE(readIdentificationBag(path, options, &poses, &commands, &error)) << error;
  const AttitudeFit late = identifyAttitude(poses, commands, params);
  EXPECT_NEAR(late.time_constant_s - attitude.time_constant_s, kLatency_s, 0.5 * kLatency_s);
  std::remove(path.c_str());
}

TEST(IdentificationBag, ClearErrors) {
  ros::Time::init();
  std::vector<TimedPose> poses;
  std::vector<TimedCommand> commands;
  std::string error;
  EXPECT_FALSE(readIdentificationBag("/nonexistent.bag", IdentificationBagOptions{}, &poses,
                                     &commands, &error));
  EXPECT_NE(error.find("/nonexistent.bag"), std::string::npos) << error;
  const std::string path = writeBag(test::flySim(test::kConfiguredMass_kg, 1.0));
  EXPECT_FALSE(readIdentificationBag(path, IdentificationBagOptions{}, &poses, &commands, &error));
  EXPECT_NE(error.find("no messages on /pose"), std::string::npos) << error;
  std::remove(path.c_str());
}

}  // namespace
}  // namespace wrapper
}  // namespace cbf_teleop
