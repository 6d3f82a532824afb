// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
// StepClock: the step time keeps running through a clock that jumps backwards (a looping bag,
// an NTP step), so no failsafe timer freezes, and stamps map onto it consistently.
#include "cbf_teleop/core/step_clock.h"

#include <gtest/gtest.h>

#include <limits>

namespace cbf_teleop {
namespace {

TEST(StepClock, FollowsAClockThatRunsForward) {
  StepClock clock;
  EXPECT_EQ(clock.update(1000.0), 1000.0);
  EXPECT_EQ(clock.update(1000.5), 1000.5);
  EXPECT_EQ(clock.update(1000.5), 1000.5);  // the same reading twice: no jump
  EXPECT_EQ(clock.toStepTime(1000.25), 1000.25);
  EXPECT_EQ(clock.offsetS(), 0.0);
  EXPECT_EQ(clock.backwardJumps(), 0);
}

TEST(StepClock, KeepsRunningThroughABackwardJump) {
  // A bag of 60 s replayed in a loop: the clock goes 1060 → 1000 and runs on from there.
  StepClock clock;
  clock.update(1000.0);
  EXPECT_EQ(clock.update(1060.0), 1060.0);
  EXPECT_EQ(clock.update(1000.0), 1060.0);  // the jump itself: time stands still
  EXPECT_EQ(clock.backwardJumps(), 1);
  EXPECT_EQ(clock.offsetS(), 60.0);
  EXPECT_DOUBLE_EQ(clock.update(1000.01), 1060.01);  // and runs on at the clock's pace
  EXPECT_DOUBLE_EQ(clock.update(1002.5), 1062.5);
  // A pose stamped on the new time base maps next to the step time; one stamped on the old
  // base (still in flight at the jump) maps 60 s into the future.
  EXPECT_DOUBLE_EQ(clock.toStepTime(1002.49), 1062.49);
  EXPECT_DOUBLE_EQ(clock.toStepTime(1059.99), 1119.99);
}

TEST(StepClock, NeverDecreasesOverManyJumps) {
  StepClock clock;
  double previous = clock.update(5.0);
  double c = 5.0;
  for (int k = 0; k < 10000; ++k) {
    c += (k % 7 == 3) ? -0.1 * (k % 5) - 1e-9 : 0.01;  // jumps back now and then, by odd amounts
    const double t = clock.update(c);
    ASSERT_GE(t, previous) << "at k = " << k;
    previous = t;
  }
  EXPECT_GT(clock.backwardJumps(), 1000);
}

TEST(StepClock, NonFiniteReadingsAreIgnored) {
  StepClock clock;
  EXPECT_EQ(clock.update(std::numeric_limits<double>::quiet_NaN()), 0.0);
  EXPECT_EQ(clock.update(10.0), 10.0);  // the first finite reading starts it
  EXPECT_EQ(clock.update(std::numeric_limits<double>::infinity()), 10.0);
  EXPECT_EQ(clock.update(10.5), 10.5);
  EXPECT_EQ(clock.backwardJumps(), 0);
}

}  // namespace
}  // namespace cbf_teleop
