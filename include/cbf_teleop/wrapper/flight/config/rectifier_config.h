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

/// The rectifier's configuration: vehicle, rectifier, estimator and scenario, from the
/// parameter tree that config/crazyflie2.yaml (`vehicle:`), config/rectifier.yaml (`rectifier:`,
/// `estimator:`) and a config/scenarios/*.yaml file (`scenario:`, any number of constraints of
/// the types box, tube, super_ellipsoid, half_space, sphere, speed_limit) make together. Every
/// key with its unit, range and default is in doc/parameters.md, which
/// test_parameter_table checks against what these loaders read.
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
/// the errors of reading only (missing, mistyped and unknown keys), as "key: rule". With `log`,
/// every key read is appended to it.
std::vector<std::string> readRectifierConfig(const YAML::Node& root, RectifierConfig* out,
                                             KeyLog* log = nullptr);

/// readRectifierConfig(), then validate(): every error as "key: rule"; `out` is set only when the
/// list is empty.
std::vector<std::string> loadRectifierConfig(const YAML::Node& root, RectifierConfig* out);

/// Reads eq. (13)'s coefficients and the PWM range from `vehicle.thrust_map`.
ThrustMapParams readThrustMap(YamlReader thrust);

/// Reads the scenario's constraint list (`scenario.constraints`), reporting errors by key.
std::vector<ConstraintSpec> readConstraints(YamlReader& scenario);

}  // namespace wrapper
}  // namespace cbf_teleop
