// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
#pragma once

#include <limits>

namespace cbf_teleop {

/// The control step's time base: the node's clock, made to keep running when that clock jumps
/// backwards (a bag replayed with `rosbag play --clock` looping or restarted, an NTP step of the
/// wall clock) or stands still while poses keep arriving (simulated time whose /clock stopped, or
/// `/use_sim_time` left true with nothing on /clock), instead of freezing until the clock has
/// caught up or moves again. Every failsafe timer, joystick age and pose age is measured on it.
///
/// Time t = clock + offset [s]. The offset starts at 0 and grows by the size of each backward
/// jump, so t never decreases, advances exactly as the clock does between jumps, and stands still
/// only for the instant of a jump. Stamps on the clock's time base (pose stamps) map to t with
/// toStepTime(). Messages never move it: only update() does, and only from the clocks.
///
/// Stalled: the clock has stood still for longer than stall_s of the steady clock while at least
/// kMinPosesWhileStill poses arrived that could not be used (notePose(): stamped on the frozen
/// clock, or ahead of it), and none that could: the node then has no time base to judge a pose's
/// age by. A lock-step simulation moves the clock before each pose, a bag played with --clock
/// moves it between messages, a paused one sends no poses, and a clock that is only read late
/// (a starved thread) still dates the poses it lags behind, so none of them is a stall. While
/// stalled, t runs on at the steady clock's pace from where the clock stopped; when the clock
/// moves again, the offset takes up the time that ran meanwhile (t stands still for that
/// instant, as at a backward jump).
/// No allocation, no exceptions, no clock read: both clocks are arguments.
class StepClock {
 public:
  /// Poses that must arrive while the clock stands still before it counts as stalled: more than
  /// a lock-step simulation sends for one clock value.
  static constexpr int kMinPosesWhileStill = 3;

  /// stall_s [s, steady clock]: how long the clock may stand still while poses arrive; ∞ (the
  /// default) or a non-positive value: never stalled.
  explicit StepClock(double stall_s = std::numeric_limits<double>::infinity());

  /// The step time [s] at clock reading clock_s [s] and steady clock reading steady_s [s]
  /// (non-finite: no stall detection). The first finite reading starts the clock (t = clock_s);
  /// a reading below the previous one is a backward jump (the offset absorbs it); a non-finite
  /// reading returns the previous time.
  double update(double clock_s, double steady_s = std::numeric_limits<double>::quiet_NaN());

  /// A pose was fused at clock reading clock_s and steady time steady_s (also an update());
  /// `usable`: the estimator accepted it, so the clock still dates poses (the window restarts).
  void notePose(double clock_s, double steady_s, bool usable);

  /// A stamp [s] on the clock's time base, as a step time [s]: stamp_s + offset.
  double toStepTime(double stamp_s) const { return stamp_s + offset_s_; }

  /// The current step time [s] (0 before the first update()).
  double now() const { return t_s_; }

  /// step time − clock [s]: the sum of every backward jump and stall so far (0 without any).
  double offsetS() const { return offset_s_; }

  /// Backward jumps seen so far.
  long backwardJumps() const { return backward_jumps_; }

  /// The clock is stalled (see the class comment) since the last update() or notePose().
  bool stalled() const { return stalled_; }

  /// Stalls begun so far.
  long stalls() const { return stalls_; }

  /// How long [s, steady clock] the clock had stood still at the last reading with a steady
  /// time, since it last moved or last dated a pose (0 while it moves).
  double stillForS() const { return still_for_s_; }

  /// The clock reading at which it last stood still (the last reading).
  double lastClockS() const { return last_clock_s_; }

 private:
  void checkStall(double steady_s);

  double stall_s_;
  bool started_ = false;
  double last_clock_s_ = 0.0;
  double offset_s_ = 0.0;
  double t_s_ = 0.0;
  long backward_jumps_ = 0;
  // Since the clock last moved: when (steady clock), the step time then, and the poses since.
  double still_since_steady_s_ = std::numeric_limits<double>::quiet_NaN();
  double still_since_t_s_ = 0.0;
  int poses_while_still_ = 0;
  double still_for_s_ = 0.0;
  bool stalled_ = false;
  long stalls_ = 0;
};

}  // namespace cbf_teleop
