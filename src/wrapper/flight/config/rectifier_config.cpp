// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
#include "cbf_teleop/wrapper/flight/config/rectifier_config.h"

#include "cbf_teleop/core/angles.h"
#include "cbf_teleop/core/param_range.h"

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

std::vector<NamedBarrier> RectifierConfig::buildScenarioBarriers(
    std::vector<std::string>* errors) const {
  std::vector<NamedBarrier> built;
  appendPrefixed("scenario.", buildBarriers(constraints, poles, &built), errors);
  return built;
}

std::vector<std::string> RectifierConfig::validate() const {
  std::vector<std::string> errors = rectifier.validate();
  appendPrefixed("estimator.", estimator.validate(), &errors);
  checkRange("estimator.latency_compensation_s", latency_compensation_s, closedRange(0.0, 0.2),
             &errors);
  buildScenarioBarriers(&errors);
  return errors;
}

std::vector<std::string> readRectifierConfig(const YAML::Node& root, RectifierConfig* out,
                                             KeyLog* log) {
  std::vector<std::string> errors;
  YamlReader top(root, "", &errors, log);
  RectifierConfig& config = *out;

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
      rect.number("max_compensated_tilt_deg") * kDegToRad;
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
  est.rejectUnknownKeys();

  YamlReader scenario = top.child("scenario");
  config.scenario_name = scenario.text("name");
  config.poles_from_scenario = scenario.has("poles");
  if (config.poles_from_scenario) config.poles = readPoles(scenario.child("poles"));
  config.constraints = readConstraints(scenario);
  scenario.ignore("sim_start_m");
  scenario.rejectUnknownKeys();

  std::vector<std::string> unused;  // validate() reports what fails to build
  config.barriers = config.buildScenarioBarriers(&unused);
  return errors;
}

std::vector<std::string> loadRectifierConfig(const YAML::Node& root, RectifierConfig* out) {
  RectifierConfig config;
  std::vector<std::string> errors = readRectifierConfig(root, &config);
  return acceptIfValid(std::move(config), std::move(errors), out);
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

}  // namespace wrapper
}  // namespace cbf_teleop
