// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
#pragma once

namespace cbf_teleop {

/// The control step's time base: the node's clock, made to keep running when that clock jumps
/// backwards (a bag replayed with `rosbag play --clock` looping or restarted, an NTP step of the
/// wall clock) instead of freezing until the clock has caught up again. Every failsafe timer,
/// joystick age and pose age is measured on it.
///
/// Time t = clock + offset [s]. The offset starts at 0 and grows by the size of each backward
/// jump, so t never decreases, advances exactly as the clock does between jumps, and stands still
/// only for the instant of a jump. Stamps on the clock's time base (pose stamps) map to t with
/// toStepTime(). Messages never move it: only update() does, and only from the clock.
/// No allocation, no exceptions, no clock read: the clock is an argument.
class StepClock {
 public:
  /// The step time [s] at clock reading clock_s [s]. The first finite reading starts the clock
  /// (t = clock_s); a reading below the previous one is a backward jump (the offset absorbs it);
  /// a non-finite reading returns the previous time.
  double update(double clock_s);

  /// A stamp [s] on the clock's time base, as a step time [s]: stamp_s + offset.
  double toStepTime(double stamp_s) const { return stamp_s + offset_s_; }

  /// The current step time [s] (0 before the first update()).
  double now() const { return t_s_; }

  /// step time − clock [s]: the sum of every backward jump so far (0 without any).
  double offsetS() const { return offset_s_; }

  /// Backward jumps seen so far.
  long backwardJumps() const { return backward_jumps_; }

 private:
  bool started_ = false;
  double last_clock_s_ = 0.0;
  double offset_s_ = 0.0;
  double t_s_ = 0.0;
  long backward_jumps_ = 0;
};

}  // namespace cbf_teleop
