// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
// The node's flight-day keys: the shipped file loads them, out-of-range values are
// rejected by key, and the trims reach cmd_vel only with thrust.
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <string>
#include <vector>

#include "cbf_teleop/wrapper/flight/config/node_config.h"
#include "cbf_teleop/wrapper/flight/conversions.h"
#include "shipped_config.h"

namespace cbf_teleop {
namespace wrapper {
namespace {

bool has(const std::vector<std::string>& errors, const std::string& text) {
  for (const std::string& e : errors) {
    if (e.find(text) != std::string::npos) return true;
  }
  return false;
}

TEST(FlightDayConfig, ShippedFileLoads) {
  NodeConfig config;
  const std::vector<std::string> errors = loadNodeConfig(shippedNodeTree(), &config);
  ASSERT_TRUE(errors.empty()) << errors.front();
  EXPECT_TRUE(config.link_check);
  EXPECT_EQ(config.link_topic, "");
  EXPECT_EQ(config.link_ready_service, "");  // rectifier.launch and teleop.launch set it
  EXPECT_DOUBLE_EQ(config.emergency_timeout_s, 1.0);
  EXPECT_DOUBLE_EQ(config.shutdown_zero_s, 0.5);
  EXPECT_DOUBLE_EQ(config.trim.roll_deg, 0.0);
  EXPECT_DOUBLE_EQ(config.supervisor.link_timeout_s, 0.5);
  EXPECT_DOUBLE_EQ(config.supervisor.arm_thrust_slew_pwm_per_s, 120000.0);
}

TEST(FlightDayConfig, BadValuesAreRejectedByKey) {
  YAML::Node tree = shippedNodeTree();
  tree["node"]["link_check"] = "sometimes";
  tree["node"]["emergency_timeout_s"] = 0.0;
  tree["node"]["shutdown_zero_s"] = 10.0;
  tree["node"]["roll_trim_deg"] = 12.0;
  tree["node"]["link_ready_service"] = "update params";
  tree["supervisor"]["link_timeout_s"] = 3.0;
  tree["vehicle"]["thrust_map"]["pwm_max"] = 65535.0;
  const std::vector<std::string> e = loadNodeConfig(tree, nullptr);
  ASSERT_FALSE(e.empty());
  for (const char* message :
       {"node.link_check: must be cmd_vel_subscriber or none",
        "node.emergency_timeout_s: must be in (0, 5]", "node.shutdown_zero_s: must be in [0.1, 5]",
        "node.roll_trim_deg: must be in [-10, 10]",
        "node.link_ready_service: must be a valid ROS name or empty",
        "supervisor.link_timeout_s: must be in (0, 2]", "pwm_max: must be at most 60000"}) {
    EXPECT_TRUE(has(e, message)) << message << " missing; the first error: " << e.front();
  }
}

TEST(FlightDayConfig, TrimsOnlyWithThrust) {
  const CmdVelTrim trim{1.5, -0.5};
  const geometry_msgs::Twist zero = toTwist(CrazyflieCommand{}, trim);
  EXPECT_EQ(zero.linear.x, 0.0);
  EXPECT_EQ(zero.linear.y, 0.0);
  const CrazyflieCommand flying{0.0, 0.0, 0.0, 30000.0};
  const geometry_msgs::Twist t = toTwist(flying, trim);
  EXPECT_DOUBLE_EQ(t.linear.y, 1.5);   // roll, added as crazyflie_server adds roll_trim
  EXPECT_DOUBLE_EQ(t.linear.x, -0.5);  // pitch
  EXPECT_DOUBLE_EQ(t.linear.z, 30000.0);
}

}  // namespace
}  // namespace wrapper
}  // namespace cbf_teleop
