// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
#pragma once

#include <Eigen/Core>

#include <array>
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

/// A rectified step counts as an override a pilot notices only when ‖û − u‖ exceeds this
/// [m/s²]: about 1.2° of tilt (g·tan 1.2°), less than a gamepad's stick noise and the smallest
/// correction a person feels. Smaller changes are counted apart (overridden_steps).
constexpr double kOverrideThreshold_mps2 = 0.2;

/// Upper edges [m] of the distance bins of FlightSummary::overrides_by_distance, the distance being
/// the smallest h of the position barriers at the true position (the nearest wall, to first
/// order); the last bin holds everything farther, a bin of its own everything outside (h < 0).
constexpr std::array<double, 5> kOverrideDistanceEdges_m = {0.02, 0.05, 0.1, 0.15, 0.2};
constexpr std::size_t kOverrideDistanceBins = kOverrideDistanceEdges_m.size() + 2;

/// Rectified steps and overrides above kOverrideThreshold_mps2 at one distance from the walls.
struct OverrideBin {
  long steps = 0;
  long overridden = 0;
};

/// What a flight came to: the numbers the README's summary and the closed-loop tests use.
struct FlightSummary {
  double duration_s = 0.0;  ///< Time observed.
  double airborne_s = 0.0;  ///< Time above the floor (z > 0.05 m).
  std::vector<BarrierRecord> barriers;
  double deepest_violation_m = 0.0;  ///< max(0, −min h) over engaged barriers [m].
  std::string deepest_barrier;
  long steps = 0;             ///< Rectifier steps seen.
  long overridden_steps = 0;  ///< Steps whose command differs from the pilot's at all.
  /// Steps with ‖û − u‖ > kOverrideThreshold_mps2: the overrides a pilot notices.
  long significant_overrides = 0;
  double deviation_sum_mps2 = 0.0;  ///< Σ ‖û − u‖ over the rectifier steps [m/s²].
  /// By distance to the nearest wall at the step: [0] outside (h < 0), [1 + i] below
  /// kOverrideDistanceEdges_m[i] (and at or above the edge before), the last one farther.
  std::array<OverrideBin, kOverrideDistanceBins> overrides_by_distance{};
  long relaxed_steps = 0;  ///< QP infeasible, barrier rows relaxed.
  Expertise expertise;     ///< eq. (21), as the rectifier reported it last.
  bool crashed = false;
  std::string crash;  ///< Reason, time, place and speed of a crash.

  double overriddenFraction() const {
    return steps > 0 ? static_cast<double>(overridden_steps) / static_cast<double>(steps) : 0.0;
  }
  /// significant_overrides / steps (0 without steps).
  double significantOverrideFraction() const {
    return steps > 0 ? static_cast<double>(significant_overrides) / static_cast<double>(steps)
                     : 0.0;
  }
  /// Mean ‖û − u‖ over the rectifier steps [m/s²] (0 without steps).
  double meanDeviation_mps2() const { return steps > 0 ? deviation_sum_mps2 / steps : 0.0; }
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
  /// which is not a position barrier, is skipped). The smallest of them is the distance the
  /// following rectifier steps are binned by.
  void addTruth(double t_s, const Eigen::Vector3d& position_m);
  /// One rectifier step: whether it changed the pilot's command, whether it relaxed the QP,
  /// ‖û − u‖ [m/s²] (the change of the pilot's acceleration, eq. (8) → eq. (11)) and the
  /// running expertise.
  void addRectifierStep(bool overridden, bool relaxed, double deviation_mps2,
                        const Expertise& expertise);
  void setCrash(const std::string& description);

  const FlightSummary& summary() const { return summary_; }

 private:
  std::vector<NamedBarrier> barriers_;
  FlightSummary summary_;
  bool has_time_ = false;
  double nearest_h_m_ = 1e9;  ///< Smallest position-barrier h at the last true position [m].
  double t_first_s_ = 0.0;
  double t_last_s_ = 0.0;
};

}  // namespace cbf_teleop
