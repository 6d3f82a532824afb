// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
#include "cbf_teleop/wrapper/flight/config.h"

#include <ros/names.h>

#include <cmath>
#include <sstream>

#include "cbf_teleop/core/angles.h"

namespace cbf_teleop {
namespace wrapper {
namespace {

PolePair readPolePair(YamlReader& r, const std::string& key) {
  const Eigen::Vector2d p = r.vector2(key);
  return PolePair{p.x(), p.y()};
}

PoleConfig readPoles(YamlReader poles) {
  PoleConfig config;
  config.horizontal = readPolePair(poles, "horizontal_per_s");
  config.vertical = readPolePair(poles, "vertical_per_s");
  poles.rejectUnknownKeys();
  return config;
}

}  // namespace

std::vector<ConstraintSpec> readConstraints(YamlReader& scenario) {
  std::vector<ConstraintSpec> specs;
  for (YamlReader& c : scenario.sequence("constraints")) {
    const std::string type = c.text("type");
    const std::string name = c.text("name");
    if (type == "box") {
      BoxSpec s;
      s.name = name;
      s.min_m = c.vector3("min_m");
      s.max_m = c.vector3("max_m");
      specs.emplace_back(s);
    } else if (type == "tube") {
      TubeSpec s;
      s.name = name;
      s.center_xy_m = c.vector2("center_xy_m");
      s.inner_radius_m = c.number("inner_radius_m");
      s.outer_radius_m = c.number("outer_radius_m");
      s.z_min_m = c.number("z_min_m");
      s.z_max_m = c.number("z_max_m");
      specs.emplace_back(s);
    } else if (type == "super_ellipsoid") {
      SuperEllipsoidSpec s;
      s.name = name;
      s.center_m = c.vector3("center_m");
      s.half_extents_m = c.vector3("half_extents_m");
      s.exponent_r = c.number("exponent_r");
      s.exponent_n = c.number("exponent_n");
      s.clearance_m = c.number("clearance_m");
      specs.emplace_back(s);
    } else if (type == "half_space") {
      HalfSpaceSpec s;
      s.name = name;
      s.normal = c.vector3("normal");
      s.offset_m = c.number("offset_m");
      specs.emplace_back(s);
    } else if (type == "sphere") {
      SphereSpec s;
      s.name = name;
      s.center_m = c.vector3("center_m");
      s.radius_m = c.number("radius_m");
      s.keep_out = c.boolean("keep_out");
      specs.emplace_back(s);
    } else if (type == "speed_limit") {
      SpeedLimitSpec s;
      s.name = name;
      s.max_horizontal_speed_mps = c.number("max_horizontal_speed_mps");
      s.rate_per_s = c.number("rate_per_s");
      specs.emplace_back(s);
    } else {
      c.fail("type",
             "must be one of box, tube, super_ellipsoid, half_space, sphere, speed_limit (got '" +
                 type + "')");
      continue;
    }
    c.rejectUnknownKeys();
  }
  return specs;
}

std::vector<std::string> loadRectifierConfig(const YAML::Node& root, RectifierConfig* out) {
  std::vector<std::string> errors;
  YamlReader top(root, "", &errors);
  RectifierConfig config;

  YamlReader vehicle = top.child("vehicle");
  config.rectifier.acceleration_map.mass_kg = vehicle.number("mass_kg");
  config.rectifier.max_tilt_rad = vehicle.number("max_tilt_deg") * kDegToRad;
  config.rectifier.thrust_map = readThrustMap(vehicle.child("thrust_map"));
  BrakingModelParams& braking = config.rectifier.braking;
  braking.attitude_time_constant_s = vehicle.number("attitude_time_constant_s");
  braking.motor_time_constant_s = vehicle.number("motor_time_constant_s");
  RobustBrakingParams& robust = config.rectifier.robust;
  robust.attitude_dead_time_s = vehicle.number("attitude_dead_time_s");
  robust.yaw_rate_time_constant_s = vehicle.number("yaw_rate_time_constant_s");
  vehicle.rejectUnknownKeys();

  YamlReader rect = top.child("rectifier");
  const std::string model = rect.text("attitude_model");
  if (model == "exact") {
    config.rectifier.acceleration_map.model = AttitudeModel::kExact;
  } else if (model == "small_angle") {
    config.rectifier.acceleration_map.model = AttitudeModel::kSmallAngle;
  } else {
    rect.fail("attitude_model", "must be exact or small_angle (got '" + model + "')");
  }
  config.rectifier.acceleration_map.thrust_from_measured_tilt =
      rect.boolean("thrust_from_measured_tilt");
  config.rectifier.acceleration_map.max_compensated_tilt_rad =
      rect.number("max_compensated_tilt_deg", 40.0) * kDegToRad;
  config.rectifier.attitude_lag_compensation_s = rect.number("attitude_lag_compensation_s");
  const std::string barrier_model = rect.text("barrier_model");
  if (!parseBarrierModelKind(barrier_model, &config.rectifier.barrier_model)) {
    rect.fail("barrier_model",
              "must be robust_braking, braking or paper_ecbf (got '" + barrier_model + "')");
  }
  braking.radio_latency_s = rect.number("radio_latency_s");
  YamlReader brk = rect.child("braking");
  braking.horizontal_budget_fraction = brk.number("horizontal_budget_fraction");
  braking.vertical_budget_fraction = brk.number("vertical_budget_fraction");
  braking.horizontal_wall_gain_per_s = brk.number("horizontal_wall_gain_per_s");
  braking.horizontal_rate_per_s = brk.number("horizontal_rate_per_s");
  braking.vertical_wall_gain_per_s = brk.number("vertical_wall_gain_per_s");
  braking.vertical_rate_per_s = brk.number("vertical_rate_per_s");
  braking.observer.time_constant_s = brk.number("disturbance_time_constant_s");
  braking.observer.max_mps2 = brk.number("max_disturbance_mps2");
  brk.rejectUnknownKeys();
  YamlReader rob = rect.child("robust_braking");
  robust.time_constant_uncertainty = rob.number("time_constant_uncertainty");
  robust.latency_uncertainty_s = rob.number("latency_uncertainty_s");
  robust.horizontal_margin_mps2 = rob.number("horizontal_margin_mps2");
  robust.vertical_margin_mps2 = rob.number("vertical_margin_mps2");
  robust.margin_band_m = rob.number("margin_band_m");
  robust.max_yaw_rate_near_walls_radps = rob.number("max_yaw_rate_near_walls_dps") * kDegToRad;
  robust.yaw_cap_distance_m = rob.number("yaw_cap_distance_m");
  robust.thrust_scale_time_constant_s = rob.number("thrust_scale_time_constant_s");
  robust.thrust_scale_range = rob.number("thrust_scale_range");
  robust.touchdown_speed_mps = rob.number("touchdown_speed_mps");
  rob.rejectUnknownKeys();
  config.rectifier.qp_weight = rect.vector3("qp_weight", Eigen::Vector3d::Ones());
  YamlReader qp = rect.optionalChild("qp");
  config.rectifier.qp.max_iterations =
      qp.integer("max_iterations", config.rectifier.qp.max_iterations);
  config.rectifier.qp.feasibility_tolerance =
      qp.number("feasibility_tolerance", config.rectifier.qp.feasibility_tolerance);
  config.rectifier.qp.relaxation_tolerance =
      qp.number("relaxation_tolerance", config.rectifier.qp.relaxation_tolerance);
  qp.rejectUnknownKeys();
  config.poles = readPoles(rect.child("poles"));
  rect.rejectUnknownKeys();

  YamlReader est = top.child("estimator");
  config.estimator.position_noise_m = est.number("position_noise_m");
  config.estimator.acceleration_noise_mps2 = est.number("acceleration_noise_mps2");
  config.estimator.vertical_acceleration_noise_mps2 =
      est.number("vertical_acceleration_noise_mps2", 0.0);
  config.estimator.max_speed_mps = est.number("max_speed_mps");
  config.estimator.jump_margin_m = est.number("jump_margin_m");
  config.estimator.max_rotation_rate_radps = est.number("max_rotation_rate_dps") * kDegToRad;
  config.estimator.rotation_jump_margin_rad = est.number("rotation_jump_margin_deg") * kDegToRad;
  config.estimator.max_gap_s = est.number("max_gap_s");
  config.estimator.coast_after_s = est.number("coast_after_s");
  config.estimator.coast_acceleration_error_mps2 = est.number("coast_acceleration_error_mps2");
  config.estimator.max_stamp_lead_s = est.number("max_stamp_lead_s");
  config.estimator.tilt_acceleration = est.boolean("tilt_acceleration", false);
  config.latency_compensation_s = est.number("latency_compensation_s");
  if (!(config.latency_compensation_s >= 0.0 && config.latency_compensation_s <= 0.2)) {
    est.fail("latency_compensation_s", "must be in [0, 0.2]");
  }
  est.rejectUnknownKeys();

  YamlReader scenario = top.child("scenario");
  config.scenario_name = scenario.text("name");
  if (scenario.has("poles")) config.poles = readPoles(scenario.child("poles"));
  config.constraints = readConstraints(scenario);
  scenario.rejectUnknownKeys();

  appendPrefixed("", config.rectifier.validate(), &errors);
  appendPrefixed("estimator.", config.estimator.validate(), &errors);
  // Validated even when other keys failed, so one run lists every problem.
  appendPrefixed("scenario.", buildBarriers(config.constraints, config.poles, &config.barriers),
                 &errors);
  if (errors.empty() && out != nullptr) *out = std::move(config);
  return errors;
}

ThrustMapParams readThrustMap(YamlReader thrust) {
  ThrustMapParams tm;
  tm.c2_n_per_pwm2 = thrust.number("c2_n_per_pwm2");
  tm.c1_n_per_pwm = thrust.number("c1_n_per_pwm");
  tm.c0_n = thrust.number("c0_n");
  tm.num_rotors = thrust.integer("num_rotors");
  tm.pwm_min = thrust.number("pwm_min");
  tm.pwm_max = thrust.number("pwm_max");
  thrust.rejectUnknownKeys();
  return tm;
}

JoystickMapping readJoystickMapping(YamlReader j) {
  JoystickMapping m;
  m.roll_axis = j.integer("roll_axis");
  m.roll_sign = j.integer("roll_sign");
  m.pitch_axis = j.integer("pitch_axis");
  m.pitch_sign = j.integer("pitch_sign");
  m.yaw_rate_axis = j.integer("yaw_rate_axis");
  m.yaw_rate_sign = j.integer("yaw_rate_sign");
  m.thrust_axis = j.integer("thrust_axis");
  m.thrust_sign = j.integer("thrust_sign");
  m.max_roll_rad = j.number("max_roll_deg") * kDegToRad;
  m.max_pitch_rad = j.number("max_pitch_deg") * kDegToRad;
  m.max_yaw_rate_radps = j.number("max_yaw_rate_dps") * kDegToRad;
  m.deadzone = j.number("deadzone");
  m.thrust_zero_below = j.number("thrust_zero_below");
  m.thrust_pwm_min_flying = j.number("thrust_pwm_min_flying");
  m.thrust_pwm_max = j.number("thrust_pwm_max");
  m.thrust_exponent = j.number("thrust_exponent");
  m.arm_button = j.integer("arm_button");
  m.disarm_button = j.integer("disarm_button");
  m.emergency_button = j.integer("emergency_button");
  j.text("name", "");
  j.rejectUnknownKeys();
  return m;
}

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
  config.link_ready_service = node.text("link_ready_service", "");
  if (!config.link_ready_service.empty() &&
      !ros::names::validate(config.link_ready_service, name_error)) {
    node.fail("link_ready_service", "must be a valid ROS name or empty (" + name_error + ")");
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
    const double max_gap_s = config.rectifier.estimator.max_gap_s;
    if (std::isfinite(p.pose_timeout_s) && std::isfinite(max_gap_s) &&
        p.pose_timeout_s > max_gap_s) {
      sup.fail("pose_timeout_s",
               "must not exceed estimator.max_gap_s, or the estimator restarts its velocity "
               "while the node still coasts");
    }
    const bool scenario_poles = root["scenario"].IsMap() && root["scenario"]["poles"].IsDefined();
    if (config.rate_hz >= 10.0 && config.rate_hz <= 1000.0) {  // else rate_hz is reported
      appendPrefixed(scenario_poles ? "scenario." : "rectifier.",
                     checkPolesForRate(config.rectifier.poles, config.rate_hz), &errors);
    }
  }

  config.joystick = readJoystickMapping(top.child("joystick"));
  appendPrefixed("joystick.", config.joystick.validate(), &errors);
  config.training = readTrainingConfig(top);
  top.rejectUnknownKeys();

  if (errors.empty() && out != nullptr) *out = std::move(config);
  return errors;
}

bool loadYamlFile(const std::string& path, YAML::Node* out, std::string* error) {
  try {
    *out = YAML::LoadFile(path);
  } catch (const YAML::BadFile&) {
    *error = path + ": cannot be read";
    return false;
  } catch (const YAML::Exception& e) {
    *error = path + ": not valid YAML: " + e.what();
    return false;
  }
  return true;
}

YAML::Node mergeYaml(const YAML::Node& base, const YAML::Node& overlay) {
  if (!base.IsMap() || !overlay.IsMap()) return YAML::Clone(overlay);
  YAML::Node merged = YAML::Clone(base);
  for (const auto& entry : overlay) {
    if (!entry.first.IsScalar()) {  // kept as it is, for YamlReader to report
      merged.force_insert(YAML::Clone(entry.first), YAML::Clone(entry.second));
      continue;
    }
    const std::string key = entry.first.Scalar();
    merged[key] =
        merged[key].IsDefined() ? mergeYaml(merged[key], entry.second) : YAML::Clone(entry.second);
  }
  return merged;
}

}  // namespace wrapper
}  // namespace cbf_teleop
