// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
#pragma once

#include <yaml-cpp/yaml.h>

#include <string>
#include <vector>

#include "cbf_teleop/core/constraint_set.h"
#include "cbf_teleop/core/rectifier.h"
#include "cbf_teleop/core/state_estimator.h"
#include "cbf_teleop/wrapper/flight/config/yaml_reader.h"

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
///   attitude_time_constant_s: 0.15   # the onboard loops' time constants (barrier_model: braking)
///   motor_time_constant_s: 0.03
///   thrust_map: {c2_n_per_pwm2: 2.130295e-11, c1_n_per_pwm: 1.032633e-6, c0_n: 5.48456e-4,
///                num_rotors: 4, pwm_min: 0.0, pwm_max: 60000.0}
/// rectifier:
///   barrier_model: braking           # or paper_ecbf (eq. (10))
///   radio_latency_s: 0.0
///   braking: {horizontal_budget_fraction: 0.6, vertical_budget_fraction: 0.4,
///             horizontal_wall_gain_per_s: 3, horizontal_rate_per_s: 2,
///             vertical_wall_gain_per_s: 12, vertical_rate_per_s: 12,
///             disturbance_time_constant_s: 1.0, max_disturbance_mps2: 2.0}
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
  bool poles_from_scenario = false;  ///< scenario.poles overrode rectifier.poles.
  std::string scenario_name;
  std::vector<ConstraintSpec> constraints;
  std::vector<NamedBarrier> barriers;  ///< buildScenarioBarriers(), set by the reader.
  StateEstimatorParams estimator;
  double latency_compensation_s = 0.0;  ///< estimator.latency_compensation_s, [0, 0.2].

  /// The barriers of `constraints` with `poles`; what fails to build goes to *errors as
  /// "scenario.<key>: rule".
  std::vector<NamedBarrier> buildScenarioBarriers(std::vector<std::string>* errors) const;
  /// Every rule broken, as "key: rule" with the key's dotted path: the rectifier's and the
  /// estimator's own rules, latency_compensation_s, and the scenario's constraints.
  std::vector<std::string> validate() const;
};

/// Reads everything above from `root` into *out (barriers built where the constraints allow):
/// the errors of reading only (missing, mistyped and unknown keys), as "key: rule".
std::vector<std::string> readRectifierConfig(const YAML::Node& root, RectifierConfig* out);

/// readRectifierConfig(), then validate(): every error as "key: rule"; `out` is set only when the
/// list is empty.
std::vector<std::string> loadRectifierConfig(const YAML::Node& root, RectifierConfig* out);

/// Reads eq. (13)'s coefficients and the PWM range from `vehicle.thrust_map`.
ThrustMapParams readThrustMap(YamlReader thrust);

/// Reads the scenario's constraint list (`scenario.constraints`), reporting errors by key.
std::vector<ConstraintSpec> readConstraints(YamlReader& scenario);

}  // namespace wrapper
}  // namespace cbf_teleop
