// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
#include "cbf_teleop/wrapper/flight/config/node_config.h"

#include <ros/names.h>

#include <cmath>
#include <sstream>

#include "cbf_teleop/core/angles.h"
#include "cbf_teleop/wrapper/flight/config/joystick_config.h"

namespace cbf_teleop {
namespace wrapper {

std::vector<std::string> loadNodeConfig(const YAML::Node& root, NodeConfig* out) {
  NodeConfig config;
  std::vector<std::string> errors = loadRectifierConfig(root, &config.rectifier);
  const bool rectifier_loaded = errors.empty();
  YamlReader top(root, "", &errors);
  // The keys loadRectifierConfig() read; listed so that rejectUnknownKeys() accepts them.
  for (const char* key : {"vehicle", "rectifier", "estimator", "scenario"}) top.optionalChild(key);

  YamlReader node = top.child("node");
  config.rate_hz = node.number("rate_hz");
  if (!(config.rate_hz >= 10.0 && config.rate_hz <= 1000.0)) {
    node.fail("rate_hz",
              "must be in [10, 1000] (the firmware levels out after 0.5 s without commands)");
  }
  const std::string trigger = node.text("trigger");
  if (trigger != "timer" && trigger != "pose") node.fail("trigger", "must be timer or pose");
  config.trigger_on_pose = trigger == "pose";
  const std::string source = node.text("pose_source");
  if (source != "topic" && source != "tf") node.fail("pose_source", "must be topic or tf");
  config.pose_from_tf = source == "tf";
  config.world_frame = node.text("world_frame");
  config.vehicle_frame = node.text("vehicle_frame");
  if (config.world_frame.empty()) node.fail("world_frame", "must not be empty");
  if (config.pose_from_tf && config.vehicle_frame.empty()) {
    node.fail("vehicle_frame", "must not be empty with pose_source: tf");
  }
  config.marker_rate_hz = node.number("marker_rate_hz");
  if (!(config.marker_rate_hz >= 1.0 && config.marker_rate_hz <= 60.0)) {
    node.fail("marker_rate_hz", "must be in [1, 60]");
  }
  config.emergency_service = node.text("emergency_service", "emergency");
  std::string name_error;
  if (!ros::names::validate(config.emergency_service, name_error)) {
    // Checked here, at start-up: resolving it when B is pressed would throw in the loop.
    node.fail("emergency_service", "must be a valid ROS name or empty (" + name_error + ")");
  }
  config.emergency_timeout_s = node.number("emergency_timeout_s");
  if (!(config.emergency_timeout_s > 0.0 && config.emergency_timeout_s <= 5.0)) {
    node.fail("emergency_timeout_s", "must be in (0, 5]");
  }
  const std::string link_check = node.text("link_check");
  if (link_check != "cmd_vel_subscriber" && link_check != "none") {
    node.fail("link_check", "must be cmd_vel_subscriber or none");
  }
  config.link_check = link_check == "cmd_vel_subscriber";
  config.link_topic = node.text("link_topic", "");
  if (!config.link_topic.empty() && !ros::names::validate(config.link_topic, name_error)) {
    node.fail("link_topic", "must be a valid ROS name or empty (" + name_error + ")");
  }
  auto trim_deg = [&node](const char* key) {
    const double v = node.number(key);
    if (!(v >= -10.0 && v <= 10.0)) node.fail(key, "must be in [-10, 10]");
    return v;
  };
  config.trim.roll_deg = trim_deg("roll_trim_deg");
  config.trim.pitch_deg = trim_deg("pitch_trim_deg");
  config.shutdown_zero_s = node.number("shutdown_zero_s");
  if (!(config.shutdown_zero_s >= 0.1 && config.shutdown_zero_s <= 5.0)) {
    node.fail("shutdown_zero_s", "must be in [0.1, 5]");
  }
  node.rejectUnknownKeys();

  YamlReader sup = top.child("supervisor");
  SupervisorParams& p = config.supervisor;
  p.pose_timeout_s = sup.number("pose_timeout_s");
  p.joy_timeout_s = sup.number("joy_timeout_s");
  p.descent_thrust_fraction = sup.number("descent_thrust_fraction");
  p.descent_duration_s = sup.number("descent_duration_s");
  p.joy_lost_hold_s = sup.number("joy_lost_hold_s");
  p.descent_speed_mps = sup.number("descent_speed_mps");
  p.landed_height_m = sup.number("landed_height_m");
  p.descent_timeout_s = sup.number("descent_timeout_s");
  p.hold_kp_per_s2 = sup.number("hold_kp_per_s2");
  p.hold_kd_per_s = sup.number("hold_kd_per_s");
  p.hold_max_accel_mps2 = sup.number("hold_max_accel_mps2");
  p.rectifier_failure_timeout_s = sup.number("rectifier_failure_timeout_s");
  p.link_timeout_s = sup.number("link_timeout_s");
  p.arm_thrust_slew_pwm_per_s = sup.number("arm_thrust_slew_pwm_per_s");
  YamlReader yaw = sup.child("yaw_hold");
  p.yaw_hold.kp_per_s = yaw.number("kp_per_s");
  p.yaw_hold.ki_per_s2 = yaw.number("ki_per_s2");
  p.yaw_hold.kd = yaw.number("kd");
  p.yaw_hold.max_yaw_rate_radps = yaw.number("max_yaw_rate_dps") * kDegToRad;
  p.yaw_hold.max_integral_radps = yaw.number("max_integral_dps") * kDegToRad;
  p.yaw_hold.stick_threshold_radps = yaw.number("stick_threshold_dps") * kDegToRad;
  p.yaw_hold.max_dt_s = yaw.number("max_dt_s");
  p.yaw_hold.setpoint_rad = yaw.number("setpoint_deg") * kDegToRad;
  yaw.rejectUnknownKeys();
  sup.rejectUnknownKeys();
  appendPrefixed("supervisor.", p.validate(), &errors);
  if (rectifier_loaded) {
    // Rules across files: they need the scenario's barriers and poles, and the node's rate.
    const double floor_m = lowestFloor_m(config.rectifier.barriers);
    if (std::isfinite(p.landed_height_m) && p.landed_height_m >= floor_m) {
      std::ostringstream rule;
      rule << "must be below the lowest floor of the scenario (" << floor_m
           << " m), or the joystick-lost landing disarms in the air";
      sup.fail("landed_height_m", rule.str());
    }
    const bool scenario_poles = root["scenario"].IsMap() && root["scenario"]["poles"].IsDefined();
    if (config.rate_hz >= 10.0 && config.rate_hz <= 1000.0) {  // else rate_hz is reported
      appendPrefixed(scenario_poles ? "scenario." : "rectifier.",
                     checkPolesForRate(config.rectifier.poles, config.rate_hz), &errors);
    }
  }

  config.joystick = readJoystickMapping(top.child("joystick"));
  appendPrefixed("joystick.", config.joystick.validate(), &errors);
  top.rejectUnknownKeys();

  if (errors.empty() && out != nullptr) *out = std::move(config);
  return errors;
}

}  // namespace wrapper
}  // namespace cbf_teleop
