// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
#pragma once

#include <Eigen/Core>

#include <array>
#include <cstdint>
#include <functional>
#include <vector>

#include "cbf_teleop/analysis/flight_monitor.h"
#include "cbf_teleop/core/flight_supervisor.h"
#include "cbf_teleop/sim/closed_loop.h"
#include "cbf_teleop/sim/pilot.h"

namespace cbf_teleop {

/// What goes wrong in one sortie of a soak.
enum class SortieFault : std::uint8_t {
  kNone = 0,
  kPoseOutage,      ///< No mocap pose for fault_duration_s from fault_start_s.
  kJoystickOutage,  ///< No gamepad message from fault_start_s to the sortie's end.
};
/// "none", "pose outage", "joystick outage": a static string.
const char* toString(SortieFault fault);

/// One sortie of a soak's cycle: a pilot who takes off from the start point, flies, lands and
/// disarms (or the fault stops it first).
struct SoakSortie {
  PilotParams pilot;  ///< Its duration_s is when the landing starts.
  Eigen::Vector3d start_m = Eigen::Vector3d::Zero();  ///< On the floor, world [m].
  SortieFault fault = SortieFault::kNone;
  double fault_start_s = 0.0;     ///< From the sortie's start [s].
  double fault_duration_s = 0.0;  ///< kPoseOutage only [s].
  /// The right stick deflected at the arm press (a thumb resting on it): roll and pitch stick
  /// in [−1, 1] added to the pilot's for arm_stick_s from its first arm press [s].
  double arm_roll_stick = 0.0, arm_pitch_stick = 0.0;
  double arm_stick_s = 0.0;
};

/// A soak: one node — the StepClock and the SupervisedRectifier of rectifier_node, constructed
/// once — flying the sorties of `cycle` over and over for duration_s of simulated time, in
/// lock step (hours in minutes). Between two sorties the vehicle is carried back to the start
/// out of the mocap's view with the gamepad put down (carry_s, no pose and no gamepad message),
/// while the node keeps stepping. The node's clock starts at clock_start_s and, once, in the
/// carry after the middle of the soak, jumps back by clock_jump_back_s (a restarted /clock).
/// The vehicle and the pilot are reset for each sortie and run on the sortie's own time, so a
/// sortie flown again later differs from its first flight only through what the node carries
/// from one flight to the next and through its clock: what a soak exists to show.
struct SoakParams {
  /// The vehicle, the node's configuration and control rate; its pilot, duration_s and start
  /// are not used (each sortie has its own). Precondition: radio_latency_s is 0 (commands reach the
  /// vehicle in the step that computed them).
  ClosedLoopConfig flight;
  std::vector<SoakSortie> cycle;  ///< Flown in order, over and over; not empty.
  double sortie_s = 50.0;         ///< Each sortie, from the first gamepad sample [s].
  double carry_s = 10.0;          ///< Between two sorties [s].
  double duration_s = 86400.0;    ///< Simulated time of the whole soak [s].
  /// The node's clock at the start [s]: 0 for simulated time, about 1.8e9 for ROS wall time
  /// (where a double resolves 0.24 µs).
  double clock_start_s = 0.0;
  double clock_jump_back_s = 0.0;  ///< ≥ 0 [s].
};

/// Entries of a per-cause count: FailsafeCause as index (kNone unused).
constexpr std::size_t kNumFailsafeCauses = 5;

/// One sortie as flown.
struct SortieRecord {
  long index = 0;        ///< Sorties flown before it.
  int slot = 0;          ///< Its place in SoakParams::cycle.
  double start_s = 0.0;  ///< Soak time of its first step [s].
  /// Ground truth from take-off to the landing, the rectifier's steps while ARMED (sortie time).
  FlightSummary summary;
  bool armed = false;                               ///< The node was ARMED in it.
  std::array<int, kNumFailsafeCauses> failsafes{};  ///< Failsafes entered in it, by cause.
  FlightMode final_mode = FlightMode::kDisarmed;    ///< At its last step.
  /// Every command of the sortie was finite with thrust in [0, pwm_max].
  bool commands_valid = true;
};

/// The whole soak.
struct SoakReport {
  long sorties = 0;
  long steps = 0;  ///< Node steps (flying and carrying).
  double simulated_s = 0.0;
  double armed_s = 0.0;
  long re_arms = 0;                                  ///< DISARMED → ARMED after the first.
  std::array<long, kNumFailsafeCauses> failsafes{};  ///< Failsafes entered, by cause.
  long clock_backward_jumps = 0;                     ///< As the node's StepClock counted them.
  bool commands_valid = true;                        ///< Every command of every step.
  /// The first flight of each slot of the cycle, to compare later flights of it with.
  std::vector<SortieRecord> first_of_slot;
};

/// Flies the soak. `on_sortie` (optional) sees each sortie as it ends, with the report so far.
/// Allocation-free after start-up: a soak's memory stays flat unless the flight code grows.
/// Preconditions: every part of `params.flight` and every pilot validates, cycle is not empty.
SoakReport runSoak(const SoakParams& params,
                   const std::function<void(const SortieRecord&, const SoakReport&)>& on_sortie);

}  // namespace cbf_teleop
