// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
#include "cbf_teleop/core/step_clock.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace cbf_teleop {

StepClock::StepClock(double stall_s)
    : stall_s_(stall_s > 0.0 ? stall_s : std::numeric_limits<double>::infinity()) {}

double StepClock::update(double clock_s, double steady_s) {
  if (!std::isfinite(clock_s)) return t_s_;
  const bool moved = !started_ || clock_s != last_clock_s_;
  if (started_ && clock_s < last_clock_s_) {
    offset_s_ += last_clock_s_ - clock_s;
    ++backward_jumps_;
  }
  if (moved) {
    // After a stall the clock resumes behind the time that ran on: carry that time over.
    if (stalled_) offset_s_ = std::max(offset_s_, t_s_ - clock_s);
    stalled_ = false;
    poses_while_still_ = 0;
    still_since_steady_s_ = steady_s;
    still_for_s_ = 0.0;
  } else {
    checkStall(steady_s);
  }
  double t = clock_s + offset_s_;
  if (stalled_) t = still_since_t_s_ + still_for_s_;
  // max(): the sum may round one ulp below the previous time right after a jump.
  t_s_ = started_ ? std::max(t_s_, t) : t;
  if (moved) still_since_t_s_ = t_s_;
  started_ = true;
  last_clock_s_ = clock_s;
  return t_s_;
}

void StepClock::notePose(double clock_s, double steady_s, bool usable) {
  update(clock_s, steady_s);
  if (!std::isfinite(clock_s)) return;
  if (usable && !stalled_) {
    // The clock still dates poses: only slow to be read (or the pose came early). Start over.
    poses_while_still_ = 0;
    still_since_steady_s_ = steady_s;
    still_since_t_s_ = t_s_;
    still_for_s_ = 0.0;
    return;
  }
  if (!usable) ++poses_while_still_;
  checkStall(steady_s);
  if (stalled_) t_s_ = std::max(t_s_, still_since_t_s_ + still_for_s_);
}

void StepClock::checkStall(double steady_s) {
  // A steady reading missing now or when the clock last moved: no judgement.
  if (!std::isfinite(steady_s) || !std::isfinite(still_since_steady_s_)) return;
  still_for_s_ = std::max(0.0, steady_s - still_since_steady_s_);
  if (!stalled_ && poses_while_still_ >= kMinPosesWhileStill && still_for_s_ > stall_s_) {
    stalled_ = true;
    ++stalls_;
  }
}

}  // namespace cbf_teleop
