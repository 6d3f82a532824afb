// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
#include "cbf_teleop/wrapper/sim/config/sim_node_config.h"

#include "cbf_teleop/core/angles.h"
#include "cbf_teleop/core/param_range.h"
#include "cbf_teleop/wrapper/flight/config/rectifier_config.h"
#include "cbf_teleop/wrapper/flight/config/yaml_reader.h"

namespace cbf_teleop {
namespace wrapper {

namespace {

/// The barriers of `constraints` for the flight summary, which reads only their values: any
/// valid poles do.
std::vector<NamedBarrier> summaryBarriers(const std::vector<ConstraintSpec>& constraints,
                                          std::vector<std::string>* errors) {
  PoleConfig unit_poles;
  unit_poles.horizontal = unit_poles.vertical = PolePair{1.0, 1.0};
  std::vector<NamedBarrier> barriers;
  appendPrefixed("scenario.", buildBarriers(constraints, unit_poles, &barriers), errors);
  return barriers;
}

}  // namespace

std::vector<std::string> SimNodeConfig::validate() const {
  std::vector<std::string> errors;
  checkRange("sim.physics_rate_hz", physics_rate_hz, closedRange(50.0, 2000.0), &errors);
  if (world_frame.empty()) errors.emplace_back("sim.world_frame: must not be empty");
  if (vehicle_frame.empty()) errors.emplace_back("sim.vehicle_frame: must not be empty");
  checkRange("sim.lockstep_timeout_s", lockstep_timeout_s, openClosedRange(0.0, 60.0), &errors);
  checkRange("sim.lockstep_joy_lag_s", lockstep_joy_lag_s, openClosedRange(0.0, 1.0), &errors);
  summaryBarriers(constraints, &errors);
  // QuadrotorSimParams names its fields, not the file's keys.
  appendPrefixed("sim: ", sim.validate(), &errors);
  return errors;
}

std::vector<std::string> loadSimNodeConfig(const YAML::Node& root, SimNodeConfig* out,
                                           KeyLog* log) {
  std::vector<std::string> errors;
  YamlReader top(root, "", &errors, log);
  SimNodeConfig config;
  config.sim = crazyflie2SimParams();
  YamlReader sim = top.child("sim");
  config.sim.seed = static_cast<std::uint64_t>(sim.integer("seed"));
  config.physics_rate_hz = sim.number("physics_rate_hz");
  config.sim.mocap_rate_hz = sim.number("mocap_rate_hz");
  config.sim.mocap_latency_s = sim.number("mocap_latency_s");
  config.sim.mocap_position_noise_std_m = sim.number("mocap_position_noise_m");
  config.sim.mocap_orientation_noise_std_rad = sim.number("mocap_orientation_noise_rad");
  const std::string stamp = sim.text("mocap_stamp");
  if (stamp != "delivery" && stamp != "sample")
    sim.fail("mocap_stamp", "must be delivery or sample");
  config.stamp_with_delivery_time = stamp == "delivery";
  config.sim.wind_gust_std_n = sim.number("wind_gust_std_n");
  config.sim.wind_correlation_time_s = sim.number("wind_correlation_time_s");
  config.sim.wind_enabled = config.sim.wind_gust_std_n > 0.0;
  config.world_frame = sim.text("world_frame");
  config.vehicle_frame = sim.text("vehicle_frame");
  config.start_yaw_rad = sim.number("start_yaw_deg") * kDegToRad;
  config.duration_s = sim.number("duration_s");
  config.summary_file = sim.text("summary_file", "");
  config.lockstep = sim.boolean("lockstep", false);
  config.lockstep_timeout_s = sim.number("lockstep_timeout_s", 2.0);
  config.lockstep_joy_lag_s = sim.number("lockstep_joy_lag_s", 0.04);
  sim.rejectUnknownKeys();

  YamlReader scenario = top.child("scenario");
  scenario.text("name");
  scenario.ignore("poles");
  config.start_m = scenario.vector3("sim_start_m");
  config.constraints = readConstraints(scenario);
  for (const ConstraintSpec& spec : config.constraints) {
    if (const auto* o = std::get_if<SuperEllipsoidSpec>(&spec)) {
      config.sim.obstacles.push_back(ObstacleBox{o->center_m, o->half_extents_m});
    }
  }
  std::vector<std::string> unused;  // validate() reports what fails to build
  config.barriers = summaryBarriers(config.constraints, &unused);
  return acceptIfValid(std::move(config), std::move(errors), out);
}

}  // namespace wrapper
}  // namespace cbf_teleop
