// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
#pragma once

#include <yaml-cpp/yaml.h>

#include <Eigen/Core>

#include <string>
#include <vector>

#include "cbf_teleop/core/constraint_set.h"
#include "cbf_teleop/sim/quadrotor_sim.h"
#include "cbf_teleop/wrapper/flight/config/yaml_reader.h"

namespace cbf_teleop {
namespace wrapper {

/// quadrotor_sim_node's settings: config/sim.yaml and the scenario (its obstacles, the start
/// point).
struct SimNodeConfig {
  QuadrotorSimParams sim;
  double physics_rate_hz = 0.0;  ///< [50, 2000]; the model integrates at its own 1 kHz step.
  bool stamp_with_delivery_time = true;
  std::string world_frame;                            ///< Not empty.
  std::string vehicle_frame;                          ///< Not empty.
  Eigen::Vector3d start_m = Eigen::Vector3d::Zero();  ///< scenario.sim_start_m, on the floor.
  double start_yaw_rad = 0.0;                         ///< sim.start_yaw_deg.
  double duration_s = 0.0;
  std::string summary_file;
  /// Lock-step: the node owns /clock (run everything with /use_sim_time) and, once both a
  /// gamepad on `joy` and the rectifier's status are heard, advances past a pose only after the
  /// rectifier has fused it (its status), and past time t only once `joy` has a sample stamped
  /// after t − lockstep_joy_lag_s; each wait ends after lockstep_timeout_s of wall time at most,
  /// and a node that timed out is not waited for until it is heard again. Simulated time then
  /// runs as fast as the loop answers and a loaded machine changes only the wall time. Until
  /// both are heard, and while either is silent, it runs at real time, so that a node starting
  /// late on a loaded machine finds the flight where it would be in real time. For scripted
  /// pilots (a person cannot fly faster than real time).
  bool lockstep = false;
  double lockstep_timeout_s = 0.0;          ///< (0, 60].
  double lockstep_joy_lag_s = 0.0;          ///< (0, 1].
  std::vector<ConstraintSpec> constraints;  ///< The scenario's.
  std::vector<NamedBarrier> barriers;       ///< Of the constraints, for the summary.

  /// Every rule broken, as "key: rule": the settings above, the scenario's constraints, and
  /// QuadrotorSimParams::validate() ("sim: <field>: rule", the struct's field names).
  std::vector<std::string> validate() const;
};

/// Reads `sim:` and `scenario:` (its sim_start_m, and its super-ellipsoids, which become the
/// physical obstacle boxes of their half extents) and validates them: every error as
/// "key: rule"; `out` is set only when the list is empty.
std::vector<std::string> loadSimNodeConfig(const YAML::Node& root, SimNodeConfig* out,
                                           KeyLog* log = nullptr);

}  // namespace wrapper
}  // namespace cbf_teleop
