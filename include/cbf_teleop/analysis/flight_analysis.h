// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
#pragma once

#include <Eigen/Core>

#include <cstdint>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "cbf_teleop/analysis/flight_monitor.h"
#include "cbf_teleop/core/command.h"
#include "cbf_teleop/core/constraint_set.h"
#include "cbf_teleop/core/expertise.h"
#include "cbf_teleop/core/flight_supervisor.h"
#include "cbf_teleop/core/rectifier.h"
#include "cbf_teleop/core/supervised_rectifier.h"

// The analysis of a flight, one control step at a time: what the rectifier saw and decided at
// each step (ReplayRow) summed up into closest approaches, time in violation, overrides and the
// expertise of eq. (21) (FlightAnalyzer → ReplaySummary). The offline replay
// (wrapper/replay/bag_replay.h) fills the rows from a bag; nothing here knows where they come from.
// Offline only: allocates.

namespace cbf_teleop {

/// One control step: the inputs the rectifier saw and what it decided.
struct ReplayRow {
  long index = 0;          ///< Position in the replay, from 0.
  std::uint32_t tick = 0;  ///< The node's step number (status), or the synthesised one.
  double stamp_s = 0.0;    ///< Tick time, ROS time [s].
  double t_s = 0.0;        ///< Since the first replayed tick [s].
  FlightMode mode = FlightMode::kDisarmed;
  const char* reason = "";  ///< Static text of the supervisor.
  bool just_armed = false;
  bool qp_relaxed = false;        ///< SupervisorDecision::qp_relaxed.
  bool rectifier_failed = false;  ///< SupervisorDecision::rectifier_failed.
  bool estimator_initialized = false;
  VehicleState state;  ///< What the rectifier saw (world ENU; zero while not initialised).
  double pose_age_s = std::numeric_limits<double>::infinity();
  CrazyflieCommand pilot;         ///< What the supervisor gave the rectifier (pilot + yaw hold).
  CrazyflieCommand command;       ///< The final command (what cmd_vel carried).
  double pilot_thrust_n = 0.0;    ///< eq. (13) of pilot.thrust_pwm [N].
  double command_thrust_n = 0.0;  ///< eq. (13) of command.thrust_pwm [N].
  bool rectified = false;         ///< The rectifier ran; `result` is valid.
  RectifierResult result;
  /// h of every barrier at `state` [m, or m/s for a speed limit] (NaN without a state): the
  /// position barriers at the estimated position, a speed limit at the estimated velocity.
  std::vector<double> h;
  bool has_truth = false;  ///< The bag has ground truth; truth_position_m is the latest one.
  Eigen::Vector3d truth_position_m = Eigen::Vector3d::Zero();
  /// 1: equal to the recorded status bit for bit, 0: differs, −1: nothing recorded to compare.
  int matches = -1;
  /// The step this row was made of (a training round is scored from it): valid only while the
  /// row is handed to its callback, null in a copy kept beyond it.
  const SupervisedStep* step = nullptr;
};

/// Closest approach to one barrier while ARMED, from the first armed step at which h ≥ 0.
struct ConstraintReport {
  std::string name;
  bool engaged = false;  ///< h ≥ 0 was seen while armed (from then on a violation counts).
  double min_h = std::numeric_limits<double>::infinity();  ///< [m] (speed limit: [m/s]).
  double min_h_t_s = 0.0;            ///< When, since the first replayed tick [s].
  double time_in_violation_s = 0.0;  ///< Armed time with h < 0 once engaged (zero-order hold).
};

/// What a flight came to.
struct ReplaySummary {
  double duration_s = 0.0;  ///< First to last replayed tick.
  double armed_s = 0.0;     ///< Time in ARMED (zero-order hold per tick).
  long ticks = 0;
  long armed_ticks = 0;
  long flights = 0;                           ///< Arming periods.
  std::vector<ConstraintReport> constraints;  ///< At the estimate (see ReplayRow::h).
  double deepest_violation = 0.0;             ///< max(0, −min h) over engaged constraints.
  std::string deepest_constraint;
  long rectified_ticks = 0;   ///< ARMED ticks the rectifier ran on (FlightMonitor::steps).
  long overridden_ticks = 0;  ///< Of those, ticks whose command differs from the pilot's.
  long relaxed_ticks = 0;     ///< QP infeasible, rows relaxed.
  long failed_ticks = 0;      ///< Rectifier result unusable (supervisor substituted).
  /// overridden_ticks / rectified_ticks, 0 without rectified ticks.
  double overriddenFraction() const {
    return rectified_ticks > 0 ? static_cast<double>(overridden_ticks) / rectified_ticks : 0.0;
  }
  /// eq. (21) over every ARMED tick, as the node accumulates it (ExpertiseAccumulator, reset
  /// at arming); several flights combine as Σ∫ / Σ duration. acceleration_m2ps4 is the total.
  Expertise expertise;
  bool has_truth = false;  ///< Ground truth was in the bag: truth_constraints are valid.
  std::vector<ConstraintReport> truth_constraints;  ///< Position barriers on ground truth.
  double truth_deepest_violation_m = 0.0;
};

/// h of `barrier` at `state`: a position barrier at the position [m], a speed limit at the
/// velocity [m/s]. Where the analysis judges closest approaches to the estimate.
double barrierValueAt(const Barrier& barrier, const VehicleState& state);

/// Accumulates a ReplaySummary from rows (one per tick, in order). Offline only: allocates.
class FlightAnalyzer {
 public:
  /// `names`: the barriers in the order of ReplayRow::h. `truth_barriers` (optional, same order)
  /// evaluates ground truth with a FlightMonitor; pass an empty list to skip it.
  FlightAnalyzer(std::vector<std::string> names, std::vector<NamedBarrier> truth_barriers);

  /// The next tick; its decision holds until the next row's stamp_s (zero-order hold).
  void add(const ReplayRow& row);
  /// The summary of the rows so far (the last row's decision counts for no time).
  ReplaySummary summary() const;

 private:
  void tally(std::vector<ConstraintReport>* reports, std::size_t i, double h, double t_s);

  std::vector<NamedBarrier> truth_barriers_;
  std::unique_ptr<FlightMonitor> truth_monitor_;  ///< Closest approach on ground truth.
  std::vector<double> truth_violation_s_;
  ReplaySummary summary_;
  bool has_previous_ = false;
  ReplayRow previous_;  ///< Holds from its tick to the next (zero-order hold).
  double first_stamp_s_ = 0.0;
  ExpertiseAccumulator expertise_;
  double past_integral_[4] = {0.0, 0.0, 0.0, 0.0};  ///< ∫ of finished flights.
  double past_duration_s_ = 0.0;
  long past_flights_with_time_ = 0;
};

}  // namespace cbf_teleop
