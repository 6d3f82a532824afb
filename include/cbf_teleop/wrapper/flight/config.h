// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
#pragma once

#include <yaml-cpp/yaml.h>

#include <string>
#include <vector>

#include "cbf_teleop/core/constraint_set.h"
#include "cbf_teleop/core/flight_supervisor.h"
#include "cbf_teleop/core/joystick_map.h"
#include "cbf_teleop/core/rectifier.h"
#include "cbf_teleop/core/state_estimator.h"
#include "cbf_teleop/wrapper/flight/conversions.h"
#include "cbf_teleop/wrapper/flight/training_config.h"
#include "cbf_teleop/wrapper/flight/yaml_reader.h"

namespace cbf_teleop {
namespace wrapper {

/// The rectifier's configuration: vehicle, rectifier, estimator and scenario, loaded from the
/// parameter tree that config/crazyflie2.yaml, config/rectifier.yaml and a
/// config/scenarios/*.yaml file make together:
///
/// ```yaml
/// vehicle:
///   mass_kg: 0.033
///   max_tilt_deg: 30.0
///   attitude_time_constant_s: 0.15   # the onboard loops (barrier_model: braking, robust_braking)
///   motor_time_constant_s: 0.03
///   attitude_dead_time_s: 0.015      # robust_braking
///   yaw_rate_time_constant_s: 0.06   # robust_braking
///   thrust_map: {c2_n_per_pwm2: 2.130295e-11, c1_n_per_pwm: 1.032633e-6, c0_n: 5.48456e-4,
///                num_rotors: 4, pwm_min: 0.0, pwm_max: 60000.0}
/// rectifier:
///   barrier_model: robust_braking    # or braking, or paper_ecbf (eq. (10))
///   radio_latency_s: 0.0
///   braking: {horizontal_budget_fraction: 0.6, vertical_budget_fraction: 0.4,
///             horizontal_wall_gain_per_s: 3, horizontal_rate_per_s: 2,
///             vertical_wall_gain_per_s: 12, vertical_rate_per_s: 12,
///             disturbance_time_constant_s: 1.0, max_disturbance_mps2: 2.0}
///   robust_braking: {time_constant_uncertainty: 0.3, latency_uncertainty_s: 0.01,
///                    horizontal_margin_mps2: 0.3, vertical_margin_mps2: 0.5, margin_band_m: 0.2,
///                    max_yaw_rate_near_walls_dps: 60, yaw_cap_distance_m: 0.3,
///                    thrust_scale_time_constant_s: 0.5, thrust_scale_range: 0.4,
///                    touchdown_speed_mps: 0.3}
///   attitude_model: exact            # or small_angle
///   thrust_from_measured_tilt: true
///   max_compensated_tilt_deg: 40.0
///   qp_weight: [1.0, 1.0, 1.0]       # optional
///   poles: {horizontal_per_s: [1.5, 1.5], vertical_per_s: [8.0, 8.0]}
/// estimator: {position_noise_m: 0.001, acceleration_noise_mps2: 1.0,
///             vertical_acceleration_noise_mps2: 3.0,  # optional, 0 or absent: as horizontal
///             max_speed_mps: 6.0,
///             jump_margin_m: 0.05, max_gap_s: 0.2, max_stamp_lead_s: 0.15,
///             latency_compensation_s: 0.01,
///             tilt_acceleration: true}           # optional, default false
/// scenario:
///   name: box
///   poles: {...}                     # optional: overrides rectifier.poles
///   constraints:                     # any number, any mix of types
///     - {type: box, name: box, min_m: [-1, -1, 0.6], max_m: [1, 1, 1.0]}
///     - {type: tube, name: tube, center_xy_m: [0, 0], inner_radius_m: 0.6,
///        outer_radius_m: 0.8, z_min_m: 0.6, z_max_m: 1.0}
///     - {type: super_ellipsoid, name: obstacle, center_m: [0, 0, 0.4],
///        half_extents_m: [0.1, 0.2, 0.4], exponent_r: 4, exponent_n: 4, clearance_m: 0.25}
///     - {type: half_space, name: wall, normal: [1, 0, 0], offset_m: -1.5}
///     - {type: sphere, name: lamp, center_m: [0, 0, 2], radius_m: 0.3, keep_out: true}
/// ```
struct RectifierConfig {
  RectifierParams rectifier;
  PoleConfig poles;
  std::string scenario_name;
  std::vector<ConstraintSpec> constraints;
  std::vector<NamedBarrier> barriers;  ///< Built from constraints and poles.
  StateEstimatorParams estimator;
  double latency_compensation_s = 0.0;
};

/// Loads and validates everything above from `root`. Returns every error as "key: rule" (the
/// keys are dotted paths into the tree); `out` is complete only when the list is empty.
std::vector<std::string> loadRectifierConfig(const YAML::Node& root, RectifierConfig* out);

/// Everything rectifier_node needs: the rectifier configuration plus the supervisor (timeouts,
/// failsafes, yaw hold), the joystick mapping (config/joystick/*.yaml) and the node's own
/// settings:
///
/// ```yaml
/// node:
///   rate_hz: 100                # timer rate of the control step, [10, 1000]
///   trigger: pose               # pose: step on every pose, the timer (rate_hz) steps only
///                               # when none has for 1.5 periods | timer: rate_hz only
///   pose_source: topic          # topic (geometry_msgs/PoseStamped "pose") | tf
///   world_frame: world          # frames of the tf lookup (pose_source: tf) and of the markers
///   vehicle_frame: crazyflie
///   marker_rate_hz: 20          # moving rviz markers, [1, 60]
///   emergency_service: emergency  # crazyflie_ros service called on EMERGENCY ("" = none);
///                                 # a valid ROS name (ros::names::validate), checked here
///   emergency_timeout_s: 1.0    # the call runs off the control loop; no answer by then = ERROR
///   link_check: cmd_vel_subscriber  # cmd_vel_subscriber | none (simulations without a driver)
///   link_topic: ""              # any topic the driver publishes only while linked (rssi), or ""
///   link_ready_service: ""      # a crazyflie_driver/UpdateParams service the driver answers
///                               # only once it forwards cmd_vel (update_params), or ""
///   shutdown_zero_s: 0.5        # on SIGINT/SIGTERM/rosnode kill publish zero thrust this long
///   roll_trim_deg: 0.0          # added to cmd_vel when thrust > 0 (crazyflie_add's trims), [-10,
///   10] pitch_trim_deg: 0.0
/// supervisor: {pose_timeout_s: 0.1, joy_timeout_s: 0.5, ..., yaw_hold: {...}}
/// joystick: {roll_axis: 3, roll_sign: -1, ..., max_roll_deg: 30, ...}
/// training: {database: "", pilot_name: unknown, ...}   # optional, see TrainingConfig
/// ```
struct NodeConfig {
  RectifierConfig rectifier;
  SupervisorParams supervisor;
  JoystickMapping joystick;
  double rate_hz = 0.0;
  bool trigger_on_pose = false;
  bool pose_from_tf = false;
  std::string world_frame;
  std::string vehicle_frame;
  double marker_rate_hz = 0.0;
  std::string emergency_service;
  double emergency_timeout_s = 0.0;  ///< (0, 5]
  bool link_check = true;            ///< Judge the link (FlightSupervisor policy (e)).
  std::string link_topic;            ///< Driver topic that must be fresh ("" = subscriber only).
  /// The driver's readiness probe ("" = none): called with an empty list once per link
  /// session; the link counts only once it answered (LinkObservation::ready).
  std::string link_ready_service;
  double shutdown_zero_s = 0.0;  ///< Zero thrust published on the way out [s], [0.1, 5].
  CmdVelTrim trim;               ///< node.roll_trim_deg, node.pitch_trim_deg, each in [-10, 10].
  TrainingConfig training;       ///< The training log and the haptic cue (training.*).
};

/// Loads and validates a NodeConfig; every error as "key: rule".
std::vector<std::string> loadNodeConfig(const YAML::Node& root, NodeConfig* out);

/// Reads eq. (13)'s coefficients and the PWM range from `vehicle.thrust_map`.
ThrustMapParams readThrustMap(YamlReader thrust);

/// Reads a joystick mapping from `joystick` (angles in degrees in the file).
JoystickMapping readJoystickMapping(YamlReader joystick);

/// Reads the scenario's constraint list (`scenario.constraints`), reporting errors by key.
std::vector<ConstraintSpec> readConstraints(YamlReader& scenario);

/// Reads a YAML file into *out; false (and a message in *error) if it cannot be read or parsed.
bool loadYamlFile(const std::string& path, YAML::Node* out, std::string* error);

/// Merges maps recursively (keys of `overlay` win), as rosparam does for several files.
YAML::Node mergeYaml(const YAML::Node& base, const YAML::Node& overlay);

}  // namespace wrapper
}  // namespace cbf_teleop
