// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
#pragma once

#include <Eigen/Core>

#include <functional>
#include <limits>
#include <vector>

#include "cbf_teleop/analysis/flight_monitor.h"
#include "cbf_teleop/core/flight_supervisor.h"
#include "cbf_teleop/core/joystick_map.h"
#include "cbf_teleop/core/rectifier.h"
#include "cbf_teleop/core/state_estimator.h"
#include "cbf_teleop/core/supervised_rectifier.h"
#include "cbf_teleop/sim/pilot.h"
#include "cbf_teleop/sim/quadrotor_sim.h"

namespace cbf_teleop {

/// Everything one lock-step closed-loop flight needs: the same chain as on flight day
/// (pilot → gamepad axes → joystick map → supervisor → rectifier → Crazyflie firmware and rigid
/// body → mocap → state estimator), stepped in simulated time, far faster than real time.
struct ClosedLoopConfig {
  QuadrotorSimParams sim;
  RectifierParams rectifier;
  std::vector<NamedBarrier> barriers;
  StateEstimatorParams estimator;
  double latency_compensation_s = 0.0;  ///< The estimate is predicted this far ahead [s].
  SupervisorParams supervisor;
  JoystickMapping joystick;
  PilotParams pilot;
  double control_rate_hz = 100.0;  ///< rectifier_node's rate_hz.
  /// Radio latency [s], in [0, 0.5]: a command sent at t reaches the vehicle's firmware at
  /// t + this (the crazyradio link and the firmware's setpoint queue). The rectifier is not
  /// told; latency_compensation_s is what it assumes of all latencies.
  double radio_latency_s = 0.0;
  double duration_s = 60.0;  ///< Simulated time [s].
  /// From this time [s] on the gamepad's disarm button is held, whatever the pilot does: a
  /// pilot who ends the flight by disarming (a practice round) instead of landing into the floor
  /// barrier. +∞: the pilot's own script decides.
  double disarm_at_s = std::numeric_limits<double>::infinity();
  Eigen::Vector3d start_m = Eigen::Vector3d::Zero();  ///< On the floor.
  double start_yaw_rad = 0.0;
};

/// One control step of a closed-loop flight, for logging.
struct ClosedLoopStep {
  double t_s = 0.0;
  const QuadrotorState* truth = nullptr;
  const PilotOutput* pilot = nullptr;
  const SupervisorDecision* decision = nullptr;
  const RectifierResult* result = nullptr;     ///< Null when the rectifier did not run.
  const VehicleState* estimate = nullptr;      ///< What the supervisor and rectifier were given.
  const SupervisedStep* supervised = nullptr;  ///< The whole step, as the node sees it.
};

/// Flies it. Mocap poses are stamped with their delivery time (as vrpn_client_ros does by
/// default), so the estimator sees the latency only through latency_compensation_s. Commands
/// reach the simulator radio_latency_s after they were computed, in order.
/// `on_step` (optional) sees every control step. Preconditions: every part validates.
FlightSummary runClosedLoop(const ClosedLoopConfig& config,
                            const std::function<void(const ClosedLoopStep&)>& on_step = nullptr);

}  // namespace cbf_teleop
