// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
// The paper's three scenarios and a Crazyflie 2.x as the core tests and benchmarks use them,
// without the YAML loaders (the ROS-free tests cannot read the files). They mirror
// config/crazyflie2.yaml, config/rectifier.yaml, config/sim.yaml and config/scenarios/*.yaml;
// test_shipped_files checks that the shipped files load to the same flights.
#pragma once

#include <cmath>
#include <string>
#include <vector>

#include "cbf_teleop/core/constraint_set.h"
#include "cbf_teleop/core/flight_supervisor.h"
#include "cbf_teleop/core/rectifier.h"
#include "cbf_teleop/core/state_estimator.h"

namespace cbf_teleop {
namespace test {

inline ThrustMapParams crazyflieThrustMap() { return crazyflie2ThrustMap(); }

/// config/crazyflie2.yaml (time constants) and config/rectifier.yaml (braking section).
inline BrakingModelParams crazyflieBraking() {
  BrakingModelParams b;
  b.attitude_time_constant_s = 0.15;
  b.motor_time_constant_s = 0.03;
  b.radio_latency_s = 0.0;
  b.horizontal_budget_fraction = 0.6;
  b.vertical_budget_fraction = 0.4;
  b.horizontal_wall_gain_per_s = 3.0;
  b.horizontal_rate_per_s = 2.0;
  b.vertical_wall_gain_per_s = 8.0;
  b.vertical_rate_per_s = 8.0;
  b.observer.time_constant_s = 1.0;
  b.observer.max_mps2 = 2.0;
  return b;
}

/// config/crazyflie2.yaml (dead time, yaw lag) and config/rectifier.yaml (robust_braking).
inline RobustBrakingParams crazyflieRobust() {
  RobustBrakingParams r;
  r.attitude_dead_time_s = 0.015;
  r.yaw_rate_time_constant_s = 0.06;
  r.time_constant_uncertainty = 0.3;
  r.latency_uncertainty_s = 0.01;
  r.horizontal_margin_mps2 = 0.3;
  r.vertical_margin_mps2 = 0.5;
  r.margin_band_m = 0.2;
  r.max_yaw_rate_near_walls_radps = 60.0 * M_PI / 180.0;
  r.yaw_cap_distance_m = 0.3;
  r.thrust_scale_time_constant_s = 0.5;
  r.thrust_scale_range = 0.4;
  r.touchdown_speed_mps = 0.15;
  return r;
}

inline RectifierParams crazyflieRectifier(
    AttitudeModel model, bool measured_tilt,
    BarrierModelKind barrier_model = BarrierModelKind::kPaperEcbf) {
  RectifierParams p;
  p.barrier_model = barrier_model;
  p.braking = crazyflieBraking();
  p.robust = crazyflieRobust();
  p.acceleration_map.model = model;
  p.acceleration_map.mass_kg = 0.033;
  p.acceleration_map.thrust_from_measured_tilt = measured_tilt;
  p.acceleration_map.max_compensated_tilt_rad = 40.0 * M_PI / 180.0;
  p.thrust_map = crazyflieThrustMap();
  p.max_tilt_rad = 30.0 * M_PI / 180.0;
  p.attitude_lag_compensation_s = 0.1;
  return p;
}

inline PoleConfig splitPoles() {
  PoleConfig poles;
  poles.horizontal = {1.5, 1.5};
  poles.vertical = {8.0, 8.0};
  return poles;
}

/// eq. (14) with the paper's numbers.
inline BoxSpec paperBox() {
  BoxSpec box;
  box.name = "box";
  box.min_m = Eigen::Vector3d(-1.0, -1.0, 0.6);
  box.max_m = Eigen::Vector3d(1.0, 1.0, 1.0);
  return box;
}

/// eq. (17) with the paper's numbers.
inline TubeSpec paperTube() {
  TubeSpec tube;
  tube.name = "tube";
  tube.inner_radius_m = 0.6;
  tube.outer_radius_m = 0.8;
  tube.z_min_m = 0.6;
  tube.z_max_m = 1.0;
  return tube;
}

/// eq. (20) with the paper's a = 1, b = 2, c = 4 read as decimetres (half extents 0.1, 0.2,
/// 0.4 m), standing on the floor at the centre of the box, and d_s = 0.25 m of clearance.
inline SuperEllipsoidSpec paperObstacle() {
  SuperEllipsoidSpec o;
  o.name = "obstacle";
  o.center_m = Eigen::Vector3d(0.0, 0.0, 0.4);
  o.half_extents_m = Eigen::Vector3d(0.1, 0.2, 0.4);
  o.exponent_r = 4.0;
  o.exponent_n = 4.0;
  o.clearance_m = 0.25;
  return o;
}

/// config/scenarios/<name>.yaml's sim_start_m: where the simulated vehicle stands on the floor.
inline Eigen::Vector3d simStartPoint(const std::string& name) {
  if (name == "box") return Eigen::Vector3d(0.0, 0.0, 0.0);
  if (name == "tube") return Eigen::Vector3d(0.7, 0.0, 0.0);
  return Eigen::Vector3d(0.73, 0.0, 0.0);
}

/// What keeps the tube's barriers within the tilt budget (see SpeedLimitSpec).
inline SpeedLimitSpec tubeSpeedLimit() {
  SpeedLimitSpec s;
  s.name = "speed_limit";
  s.max_horizontal_speed_mps = 0.5;
  s.rate_per_s = 2.0;
  return s;
}

/// The scenario's constraints; the tube with the hand-set speed limit that the paper's ECBF
/// needs (BarrierModelKind::kBraking derives its own).
inline std::vector<ConstraintSpec> scenarioSpecs(const std::string& name,
                                                 bool hand_set_speed_limit = true) {
  if (name == "box") return {paperBox()};
  if (name == "tube" && hand_set_speed_limit) return {paperTube(), tubeSpeedLimit()};
  if (name == "tube") return {paperTube()};
  return {paperObstacle(), paperBox()};
}

inline std::vector<NamedBarrier> scenarioBarriers(const std::string& name,
                                                  bool hand_set_speed_limit = true) {
  std::vector<NamedBarrier> barriers;
  const std::vector<std::string> errors =
      buildBarriers(scenarioSpecs(name, hand_set_speed_limit), splitPoles(), &barriers);
  return errors.empty() ? barriers : std::vector<NamedBarrier>{};
}

/// config/rectifier.yaml, estimator section.
inline StateEstimatorParams estimatorParams() {
  StateEstimatorParams p;
  p.position_noise_m = 0.001;
  p.acceleration_noise_mps2 = 1.0;
  p.vertical_acceleration_noise_mps2 = 3.0;
  p.tilt_acceleration = true;
  p.max_speed_mps = 6.0;
  p.jump_margin_m = 0.05;
  p.max_rotation_rate_radps = 1000.0 * M_PI / 180.0;
  p.rotation_jump_margin_rad = 10.0 * M_PI / 180.0;
  p.max_gap_s = 1.0;
  p.coast_after_s = 0.1;
  p.coast_acceleration_error_mps2 = 1.0;
  p.max_stamp_lead_s = 0.15;
  return p;
}
constexpr double kLatencyCompensation_s = 0.01;

/// config/rectifier.yaml, supervisor section.
inline SupervisorParams supervisorParams() {
  SupervisorParams p;
  p.pose_timeout_s = 0.5;
  p.coast_max_tilt_rad = 10.0 * M_PI / 180.0;
  p.joy_timeout_s = 0.5;
  p.descent_thrust_fraction = 0.93;
  p.descent_duration_s = 2.5;
  p.landing_speed_mps = 0.2;
  p.landing_speed_ramp_mps2 = 0.05;
  p.landing_max_speed_mps = 0.4;
  p.landing_velocity_gain_per_s = 4.0;
  p.landing_max_tilt_rad = 20.0 * M_PI / 180.0;
  p.learning_time_constant_s = 4.0;
  p.touchdown_wait_s = 3.0;
  p.joy_lost_hold_s = 2.0;
  p.descent_speed_mps = 0.3;
  p.landed_height_m = 0.08;
  p.descent_timeout_s = 10.0;
  p.hold_kp_per_s2 = 4.0;
  p.hold_kd_per_s = 3.0;
  p.hold_max_accel_mps2 = 3.0;
  p.rectifier_failure_timeout_s = 0.2;
  p.yaw_hold.kp_per_s = 3.0;
  p.yaw_hold.ki_per_s2 = 0.5;
  p.yaw_hold.kd = 0.0;
  p.yaw_hold.max_yaw_rate_radps = 90.0 * M_PI / 180.0;
  p.yaw_hold.max_integral_radps = 30.0 * M_PI / 180.0;
  p.yaw_hold.stick_threshold_radps = 5.0 * M_PI / 180.0;
  p.yaw_hold.max_dt_s = 0.1;
  p.link_timeout_s = 0.5;
  p.arm_thrust_slew_pwm_per_s = 120000.0;
  p.yaw_hold.setpoint_rad = 0.0;
  return p;
}

}  // namespace test
}  // namespace cbf_teleop
