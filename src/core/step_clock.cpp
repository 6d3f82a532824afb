// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
#include "cbf_teleop/core/step_clock.h"

#include <algorithm>
#include <cmath>

namespace cbf_teleop {

double StepClock::update(double clock_s) {
  if (!std::isfinite(clock_s)) return t_s_;
  if (started_ && clock_s < last_clock_s_) {
    offset_s_ += last_clock_s_ - clock_s;
    ++backward_jumps_;
  }
  // max(): the sum may round one ulp below the previous time right after a jump.
  t_s_ = started_ ? std::max(t_s_, clock_s + offset_s_) : clock_s;
  started_ = true;
  last_clock_s_ = clock_s;
  return t_s_;
}

}  // namespace cbf_teleop
