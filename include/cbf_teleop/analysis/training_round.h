// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
#pragma once

#include <array>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "cbf_teleop/core/constraint_set.h"
#include "cbf_teleop/core/expertise.h"
#include "cbf_teleop/core/flight_supervisor.h"
#include "cbf_teleop/core/supervised_rectifier.h"

// A practice round, one control step at a time: what the pilot's flight from arming to disarming
// came to, for the training log. Fed from what SupervisedRectifier::step() returns, so the live
// node, the bag replay and the lock-step closed loop score a round alike. No allocation after
// construction, no clock, no I/O.

namespace cbf_teleop {

/// What counts in a round. Not safety values: they only say how a flight is scored.
struct RoundParams {
  /// A rectified step counts as overridden when ‖û − u‖ exceeds this [m/s²], in (0, 10]. Below
  /// it the change is too small for a pilot to feel (0.2 m/s² is about 1° of tilt).
  double override_threshold_mps2 = 0.0;
  /// The vehicle counts as airborne while its estimated height is this far above the height at
  /// which it was armed [m], in (0, 1].
  double airborne_above_arming_m = 0.0;
  /// A constraint's closest approach counts from the first step at which the vehicle is this
  /// far inside it [m; a speed limit: m/s], in (0, 0.5]: a vehicle that arms below the box
  /// crosses its floor on take-off, which says nothing about the pilot. Excursions (h < 0) count
  /// from the first step at which h ≥ 0, as the rectifier enforces it.
  double entry_margin_m = 0.0;

  /// Every violated rule as "key: rule" (empty when valid).
  std::vector<std::string> validate() const;
};

/// How a round ended.
enum class RoundEnd : std::uint8_t {
  kInProgress = 0,   ///< Not ended (a checkpoint of a running round).
  kDisarmed,         ///< The pilot disarmed with the button.
  kLanded,           ///< The joystick-lost failsafe landed and disarmed.
  kDescentTimedOut,  ///< The joystick-lost descent timed out and disarmed.
  kDescentFinished,  ///< An open-loop failsafe descent (pose, rectifier, link) ran out, disarmed.
  kLinkBack,         ///< The link came back during a link-lost failsafe, disarmed.
  kEmergency,        ///< Emergency stop.
  /// Whoever fed the round stopped while it was running: the node shut down, a replayed bag or
  /// a simulated flight ended.
  kStopped,
  /// The process died mid-round: the training log found the round open when it was next opened.
  kInterrupted,
};

/// "in progress", "disarmed", "landed (joystick lost)", ...: a static string, never null.
const char* toString(RoundEnd end);

/// One constraint over a round, from the first step of the round at which h ≥ 0 (a vehicle that
/// arms on the floor below the box is judged from when it is first inside).
struct ConstraintRound {
  bool engaged = false;  ///< h ≥ 0 was seen in this round.
  bool entered = false;  ///< h ≥ RoundParams::entry_margin_m was seen in this round.
  /// The closest approach [m; a speed limit: m/s]: the smallest h once entered, or the
  /// smallest negative h once engaged; +∞ while there is none.
  double min_h = std::numeric_limits<double>::infinity();
  double min_h_t_s = 0.0;            ///< When, since the round started [s].
  double time_in_violation_s = 0.0;  ///< Time with h < 0 once engaged (zero-order hold) [s].

  /// The deepest excursion outside, max(0, −min h), 0 when never engaged.
  double deepestExcursion() const { return engaged && min_h < 0.0 ? -min_h : 0.0; }
};

/// What a round came to. Trivially copyable (the training log passes it between threads).
struct RoundStats {
  std::uint32_t round = 0;    ///< Rounds begun by this tracker, from 1.
  double start_s = 0.0;       ///< The arming step's time (the step clock) [s].
  double end_s = 0.0;         ///< The latest step's time [s].
  double armed_s = 0.0;       ///< Time in ARMED (zero-order hold) [s].
  double airborne_s = 0.0;    ///< Time airborne (RoundParams::airborne_above_arming_m) [s].
  long steps = 0;             ///< Steps of the round, the arming and the last one included.
  long rectified_steps = 0;   ///< ARMED steps the rectifier ran on.
  long overridden_steps = 0;  ///< Of those, steps with ‖û − u‖ > override_threshold_mps2.
  double deviation_sum_mps2 = 0.0;  ///< Σ ‖û − u‖ over the rectified steps [m/s²].
  double max_deviation_mps2 = 0.0;  ///< Largest ‖û − u‖ [m/s²].
  Expertise expertise;              ///< eq. (21) over the ARMED rectified steps, as the node's.
  long relaxed_steps = 0;           ///< QP infeasible, barrier rows relaxed.
  long failed_steps = 0;            ///< Rectifier result unusable (the supervisor substituted).
  /// Failsafes entered, per FailsafeCause (index 0, kNone, stays 0).
  std::array<int, 5> failsafes{};
  int num_constraints = 0;
  std::array<ConstraintRound, kMaxBarriers> constraints{};
  RoundEnd end = RoundEnd::kInProgress;

  double durationS() const { return end_s - start_s; }
  /// overridden_steps / rectified_steps, 0 without rectified steps.
  double overriddenShare() const {
    return rectified_steps > 0 ? static_cast<double>(overridden_steps) / rectified_steps : 0.0;
  }
  /// Mean ‖û − u‖ over the rectified steps [m/s²], 0 without any.
  double meanDeviationMps2() const {
    return rectified_steps > 0 ? deviation_sum_mps2 / rectified_steps : 0.0;
  }
  int totalFailsafes() const;
};

/// What add() did to the round.
enum class RoundUpdate : std::uint8_t {
  kNone = 0,  ///< No round running, or it goes on.
  kStarted,   ///< This step armed: a round began (stats() is its first step).
  kEnded,     ///< This step ended the round (stats().end says how).
  /// This step armed while a round was still running (the supervisor was replaced without
  /// disarming, as a replay does when the node restarted): the old round ended kStopped and
  /// its stats are in previous(); a new one began.
  kRestarted,
};

/// Accumulates RoundStats from SupervisedRectifier steps. A round is an arming: it begins at
/// the step that armed (SupervisedStep::just_armed) and ends at the first step in DISARMED or
/// EMERGENCY; failsafes in between (a joystick-lost hold that recovers, a descent) belong to it.
/// What counts:
///  * eq. (21), overrides, ‖û − u‖: the rectified steps in ARMED (as the node's expertise);
///  * the constraints: every step with a fresh pose (SupervisorDecision::pose_fresh), failsafes
///    included, at the estimate: a position barrier at the position, a speed limit at the velocity;
///  * times: zero-order hold, a step's state lasting until the next step.
/// No allocation, no exceptions after construction.
class RoundTracker {
 public:
  /// Preconditions: params.validate() is empty; `barriers` are the rectifier's (their order is
  /// RoundStats::constraints'), at most kMaxBarriers.
  RoundTracker(const RoundParams& params, std::vector<NamedBarrier> barriers);

  /// The next step (steps in time order).
  RoundUpdate add(const SupervisedStep& step);
  /// Ends a running round as `end` (kStopped: the feed stops). Returns false if none was running.
  bool finish(RoundEnd end);

  bool running() const { return running_; }
  /// The running round, or the last one that ended.
  const RoundStats& stats() const { return stats_; }
  /// The round that ended when add() returned kRestarted.
  const RoundStats& previous() const { return previous_; }
  const std::vector<NamedBarrier>& barriers() const { return barriers_; }
  const RoundParams& params() const { return params_; }

 private:
  void begin(const SupervisedStep& step);
  void accumulate(const SupervisedStep& step);

  RoundParams params_;
  std::vector<NamedBarrier> barriers_;
  RoundStats stats_;
  RoundStats previous_;
  bool running_ = false;
  std::uint32_t rounds_ = 0;
  ExpertiseAccumulator expertise_;
  double arming_height_m_ = 0.0;
  bool has_arming_height_ = false;
  // The previous step of the round (zero-order hold).
  double last_t_s_ = 0.0;
  FlightMode last_mode_ = FlightMode::kDisarmed;
  bool last_airborne_ = false;
  std::array<bool, kMaxBarriers> last_violated_{};
};

}  // namespace cbf_teleop
