// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
#include "cbf_teleop/wrapper/sim/config/sim_node_config.h"

#include "cbf_teleop/core/angles.h"
#include "cbf_teleop/wrapper/flight/config/rectifier_config.h"
#include "cbf_teleop/wrapper/flight/config/yaml_reader.h"

namespace cbf_teleop {
namespace wrapper {

std::vector<std::string> loadSimNodeConfig(const YAML::Node& root, SimNodeConfig* out) {
  std::vector<std::string> errors;
  YamlReader top(root, "", &errors);
  SimNodeConfig config;
  config.sim = crazyflie2SimParams();
  YamlReader sim = top.child("sim");
  config.sim.seed = static_cast<std::uint64_t>(sim.integer("seed"));
  config.physics_rate_hz = sim.number("physics_rate_hz");
  if (!(config.physics_rate_hz >= 50.0 && config.physics_rate_hz <= 2000.0)) {
    sim.fail("physics_rate_hz", "must be in [50, 2000]");
  }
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
  config.duration_s = sim.number("duration_s");
  config.summary_file = sim.text("summary_file", "");
  config.lockstep = sim.boolean("lockstep", false);
  config.lockstep_timeout_s = sim.number("lockstep_timeout_s", 2.0);
  if (!(config.lockstep_timeout_s > 0.0 && config.lockstep_timeout_s <= 60.0)) {
    sim.fail("lockstep_timeout_s", "must be in (0, 60]");
  }
  config.lockstep_joy_lag_s = sim.number("lockstep_joy_lag_s", 0.04);
  if (!(config.lockstep_joy_lag_s > 0.0 && config.lockstep_joy_lag_s <= 1.0)) {
    sim.fail("lockstep_joy_lag_s", "must be in (0, 1]");
  }
  sim.rejectUnknownKeys();
  config.start_m = top.vector3("start_m");
  config.start_yaw_rad = top.number("start_yaw_deg") * kDegToRad;

  YamlReader scenario = top.child("scenario");
  scenario.text("name");
  scenario.optionalChild("poles");
  const std::vector<ConstraintSpec> specs = readConstraints(scenario);
  for (const ConstraintSpec& spec : specs) {
    if (const auto* o = std::get_if<SuperEllipsoidSpec>(&spec)) {
      config.sim.obstacles.push_back(ObstacleBox{o->center_m, o->half_extents_m});
    }
  }
  PoleConfig unit_poles;  // gains are irrelevant to the summary; poles only need to be valid
  unit_poles.horizontal = unit_poles.vertical = PolePair{1.0, 1.0};
  for (const std::string& e : buildBarriers(specs, unit_poles, &config.barriers)) {
    errors.push_back("scenario." + e);
  }
  for (const std::string& e : config.sim.validate()) errors.push_back("sim: " + e);
  if (errors.empty() && out != nullptr) *out = std::move(config);
  return errors;
}

}  // namespace wrapper
}  // namespace cbf_teleop
