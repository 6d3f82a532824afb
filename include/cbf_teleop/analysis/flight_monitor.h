// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
#pragma once

#include <Eigen/Core>

#include <string>
#include <vector>

#include "cbf_teleop/core/constraint_set.h"
#include "cbf_teleop/core/expertise.h"

namespace cbf_teleop {

/// Closest approach to one barrier, judged on the true position.
struct BarrierRecord {
  std::string name;
  bool engaged = false;  ///< h ≥ 0 was seen (from then on a violation counts).
  double min_h_m = 1e9;  ///< Smallest h since engaged [m] (negative = violated).
  double min_h_time_s = 0.0;
};

/// What a flight came to: the numbers the README's summary and the closed-loop tests use.
struct FlightSummary {
  double duration_s = 0.0;  ///< Time observed.
  double airborne_s = 0.0;  ///< Time above the floor (z > 0.05 m).
  std::vector<BarrierRecord> barriers;
  double deepest_violation_m = 0.0;  ///< max(0, −min h) over engaged barriers [m].
  std::string deepest_barrier;
  long steps = 0;  ///< Rectifier steps seen.
  long overridden_steps = 0;
  long relaxed_steps = 0;  ///< QP infeasible, barrier rows relaxed.
  Expertise expertise;     ///< eq. (21), as the rectifier reported it last.
  bool crashed = false;
  std::string crash;  ///< Reason, time, place and speed of a crash.

  double overriddenFraction() const {
    return steps > 0 ? static_cast<double>(overridden_steps) / static_cast<double>(steps) : 0.0;
  }
  /// A few lines for people: seconds flown, closest approach per constraint, deepest violation,
  /// fraction of time overridden, expertise per channel, crashes.
  std::string format() const;
};

/// Accumulates a FlightSummary from ground truth and rectifier outputs (the simulator's view:
/// the true position, not the estimate). Start-up allocates; the add functions do not.
class FlightMonitor {
 public:
  explicit FlightMonitor(const std::vector<NamedBarrier>& barriers);

  /// The true position at t_s [s]; position-only barriers are evaluated (the speed limit,
  /// which is not a position barrier, is skipped).
  void addTruth(double t_s, const Eigen::Vector3d& position_m);
  /// One rectifier step: whether it changed the pilot's command, whether it relaxed the QP, and
  /// the running expertise.
  void addRectifierStep(bool overridden, bool relaxed, const Expertise& expertise);
  void setCrash(const std::string& description);

  const FlightSummary& summary() const { return summary_; }

 private:
  std::vector<NamedBarrier> barriers_;
  FlightSummary summary_;
  bool has_time_ = false;
  double t_first_s_ = 0.0;
  double t_last_s_ = 0.0;
};

}  // namespace cbf_teleop
