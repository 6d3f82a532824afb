// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
#include "cbf_teleop/wrapper/flight/config/node_config.h"

#include <ros/names.h>

#include <cmath>
#include <sstream>

#include "cbf_teleop/core/angles.h"
#include "cbf_teleop/core/param_range.h"
#include "cbf_teleop/wrapper/flight/config/joystick_config.h"

namespace cbf_teleop {
namespace wrapper {

namespace {

/// "key: must be a valid ROS name or empty (why)" for a name ROS would refuse.
void checkRosName(const std::string& key, const std::string& name,
                  std::vector<std::string>* errors) {
  std::string why;
  if (!name.empty() && !ros::names::validate(name, why)) {
    errors->push_back(key + ": must be a valid ROS name or empty (" + why + ")");
  }
}

}  // namespace

std::vector<std::string> NodeConfig::validate() const {
  std::vector<std::string> errors = rectifier.validate();
  const bool rectifier_valid = errors.empty();
  const bool rate_valid = checkRange("node.rate_hz", rate_hz, closedRange(10.0, 1000.0), &errors,
                                     "the firmware levels out after 0.5 s without commands");
  if (world_frame.empty()) errors.emplace_back("node.world_frame: must not be empty");
  if (pose_from_tf && vehicle_frame.empty()) {
    errors.emplace_back("node.vehicle_frame: must not be empty with pose_source: tf");
  }
  checkRange("node.marker_rate_hz", marker_rate_hz, closedRange(1.0, 60.0), &errors);
  checkRosName("node.emergency_service", emergency_service, &errors);
  checkRange("node.emergency_timeout_s", emergency_timeout_s, openClosedRange(0.0, 5.0), &errors);
  checkRosName("node.link_topic", link_topic, &errors);
  checkRosName("node.link_ready_service", link_ready_service, &errors);
  checkRange("node.roll_trim_deg", trim.roll_deg, closedRange(-10.0, 10.0), &errors);
  checkRange("node.pitch_trim_deg", trim.pitch_deg, closedRange(-10.0, 10.0), &errors);
  checkRange("node.shutdown_zero_s", shutdown_zero_s, closedRange(0.1, 5.0), &errors);
  appendPrefixed("supervisor.", supervisor.validate(), &errors);
  if (rectifier_valid) {
    // Rules across files: they need the scenario's barriers and poles, and the node's rate.
    std::vector<std::string> reported;  // by rectifier.validate(), which passed
    const double floor_m = lowestFloor_m(rectifier.buildScenarioBarriers(&reported));
    if (std::isfinite(supervisor.landed_height_m) && supervisor.landed_height_m >= floor_m) {
      std::ostringstream rule;
      rule << "supervisor.landed_height_m: must be below the lowest floor of the scenario ("
           << floor_m << " m), or the joystick-lost landing disarms in the air";
      errors.push_back(rule.str());
    }
    const double max_gap_s = rectifier.estimator.max_gap_s;
    if (std::isfinite(supervisor.pose_timeout_s) && std::isfinite(max_gap_s) &&
        supervisor.pose_timeout_s > max_gap_s) {
      errors.emplace_back(
          "supervisor.pose_timeout_s: must not exceed estimator.max_gap_s, or the estimator "
          "restarts its velocity while the node still coasts");
    }
    if (rate_valid) {
      appendPrefixed(rectifier.poles_from_scenario ? "scenario." : "rectifier.",
                     checkPolesForRate(rectifier.poles, rate_hz), &errors);
    }
  }
  appendPrefixed("joystick.", joystick.validate(), &errors);
  return errors;
}

std::vector<std::string> loadNodeConfig(const YAML::Node& root, NodeConfig* out, KeyLog* log) {
  NodeConfig config;
  std::vector<std::string> errors = readRectifierConfig(root, &config.rectifier, log);
  YamlReader top(root, "", &errors, log);
  // The keys readRectifierConfig() read; listed so that rejectUnknownKeys() accepts them.
  for (const char* key : {"vehicle", "rectifier", "estimator", "scenario"}) top.optionalChild(key);

  YamlReader node = top.child("node");
  config.rate_hz = node.number("rate_hz");
  const std::string trigger = node.text("trigger");
  if (trigger != "timer" && trigger != "pose") node.fail("trigger", "must be timer or pose");
  config.trigger_on_pose = trigger == "pose";
  const std::string source = node.text("pose_source");
  if (source != "topic" && source != "tf") node.fail("pose_source", "must be topic or tf");
  config.pose_from_tf = source == "tf";
  config.world_frame = node.text("world_frame");
  config.vehicle_frame = node.text("vehicle_frame");
  config.marker_rate_hz = node.number("marker_rate_hz");
  config.emergency_service = node.text("emergency_service", "emergency");
  config.emergency_timeout_s = node.number("emergency_timeout_s");
  const std::string link_check = node.text("link_check");
  if (link_check != "cmd_vel_subscriber" && link_check != "none") {
    node.fail("link_check", "must be cmd_vel_subscriber or none");
  }
  config.link_check = link_check == "cmd_vel_subscriber";
  config.link_topic = node.text("link_topic", "");
  config.link_ready_service = node.text("link_ready_service", "");
  config.trim.roll_deg = node.number("roll_trim_deg");
  config.trim.pitch_deg = node.number("pitch_trim_deg");
  config.shutdown_zero_s = node.number("shutdown_zero_s");
  node.rejectUnknownKeys();

  YamlReader sup = top.child("supervisor");
  SupervisorParams& p = config.supervisor;
  p.pose_timeout_s = sup.number("pose_timeout_s");
  p.coast_max_tilt_rad = sup.number("coast_max_tilt_deg") * kDegToRad;
  p.joy_timeout_s = sup.number("joy_timeout_s");
  p.descent_thrust_fraction = sup.number("descent_thrust_fraction");
  p.descent_duration_s = sup.number("descent_duration_s");
  p.landing_speed_mps = sup.number("landing_speed_mps");
  p.landing_speed_ramp_mps2 = sup.number("landing_speed_ramp_mps2");
  p.landing_max_speed_mps = sup.number("landing_max_speed_mps");
  p.landing_velocity_gain_per_s = sup.number("landing_velocity_gain_per_s");
  p.landing_max_tilt_rad = sup.number("landing_max_tilt_deg") * kDegToRad;
  p.touchdown_wait_s = sup.number("touchdown_wait_s");
  p.learning_time_constant_s = sup.number("learning_time_constant_s");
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

  config.joystick = readJoystickMapping(top.child("joystick"));
  config.training = readTrainingConfig(top);
  top.rejectUnknownKeys();

  return acceptIfValid(std::move(config), std::move(errors), out);
}

}  // namespace wrapper
}  // namespace cbf_teleop
