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

// Simulated time whose /clock stopped while the mocap runs on at 100 Hz: after stall_s of steady
// time with poses arriving the clock is stalled and the step time runs on at the steady pace, so
// the failsafe timers run; when the clock moves again the step time continues from there.
TEST(StepClock, PosesWhileTheClockStandsStillStallItAndTheStepTimeRunsOn) {
  StepClock clock(0.1);
  double steady = 50.0;
  double sim = 1000.0;
  for (int k = 0; k < 100; ++k, steady += 0.01, sim += 0.01) clock.notePose(sim, steady, false);
  EXPECT_FALSE(clock.stalled());
  const double t_stop = clock.update(sim, steady);
  int k_stalled = -1;
  for (int k = 1; k <= 100; ++k) {  // the clock stops; poses keep arriving for 1 s
    steady += 0.01;
    clock.notePose(sim, steady, false);
    if (clock.stalled() && k_stalled < 0) k_stalled = k;
  }
  // The first pose more than 0.1 s after the clock stopped (the sums of 0.01 round either way).
  EXPECT_GE(k_stalled, 10);
  EXPECT_LE(k_stalled, 11);
  EXPECT_EQ(clock.stalls(), 1);
  EXPECT_NEAR(clock.stillForS(), 1.0, 1e-9);
  EXPECT_NEAR(clock.update(sim, steady), t_stop + 1.0, 1e-9);
  // The clock moves again (a player resumed): the step time continues, never back.
  const double t_before = clock.now();
  EXPECT_NEAR(clock.update(sim + 0.01, steady + 0.01), t_before, 1e-9);
  EXPECT_FALSE(clock.stalled());
  EXPECT_NEAR(clock.update(sim + 0.5, steady + 0.5), t_before + 0.49, 1e-9);
  EXPECT_NEAR(clock.toStepTime(sim + 0.5), clock.now(), 1e-9);  // stamps map onto it again
  EXPECT_EQ(clock.backwardJumps(), 0);
}

TEST(StepClock, UseSimTimeWithoutAClockStallsAtZero) {
  StepClock clock(0.1);
  double steady = 7.0;
  for (int k = 0; k < 30; ++k, steady += 0.01) clock.notePose(0.0, steady, false);  // ROS time is 0
  EXPECT_TRUE(clock.stalled());
  EXPECT_EQ(clock.lastClockS(), 0.0);
  EXPECT_GT(clock.now(), 0.2);
}

// What is not a stall: a lock-step simulation (the clock moves before each pose, however long
// the wall time between), a paused one (no poses), a clock that stands still only briefly, and
// a caller without a steady clock.
TEST(StepClock, LockStepPausedOrBriefStillnessIsNoStall) {
  StepClock lockstep(0.1);
  double steady = 0.0;
  double sim = 1.0;
  for (int k = 0; k < 200; ++k) {
    sim += 0.001;
    lockstep.update(sim, steady);
    steady += (k % 10 == 0) ? 0.5 : 0.002;  // the simulator waits for a slow pilot now and then
    lockstep.notePose(sim, steady, true);
    lockstep.update(sim, steady + 0.001);
  }
  EXPECT_FALSE(lockstep.stalled());
  EXPECT_EQ(lockstep.stalls(), 0);

  StepClock paused(0.1);
  paused.update(5.0, 0.0);
  for (int k = 1; k < 300; ++k) paused.update(5.0, 0.01 * k);  // steps, but no pose arrives
  EXPECT_FALSE(paused.stalled());
  EXPECT_EQ(paused.now(), 5.0);

  StepClock brief(0.1);
  for (int k = 0; k < 9; ++k) brief.notePose(5.0, 0.01 * k, false);  // 9 poses in 0.08 s
  EXPECT_FALSE(brief.stalled());

  StepClock no_steady(0.1);
  for (int k = 0; k < 300; ++k)
    no_steady.notePose(5.0, std::numeric_limits<double>::quiet_NaN(), false);
  EXPECT_FALSE(no_steady.stalled());
  StepClock never;  // no stall_s
  for (int k = 0; k < 300; ++k) never.notePose(5.0, 0.01 * k, false);
  EXPECT_FALSE(never.stalled());
}

// A lock-step simulation on a loaded machine: the thread that reads /clock runs late, so ROS
// time stands still for a while as the simulator's poses (stamped on its clock) arrive. The
// estimator still accepts them: the time base works, no stall. Once they are no longer usable
// (the clock lags them by more than the estimator's lead), it is one.
TEST(StepClock, AClockReadLateThatStillDatesItsPosesIsNoStall) {
  StepClock clock(0.1);
  double steady = 0.0;
  clock.update(10.0, steady);
  for (int k = 1; k <= 50; ++k) clock.notePose(10.0, steady += 0.01, true);  // 0.5 s
  EXPECT_FALSE(clock.stalled());
  EXPECT_EQ(clock.now(), 10.0);
  for (int k = 1; k <= 2; ++k) clock.notePose(10.0, steady += 0.05, false);
  EXPECT_FALSE(clock.stalled());  // two unusable poses in 0.1 s: not yet
  clock.notePose(10.0, steady += 0.05, false);
  EXPECT_TRUE(clock.stalled());
  EXPECT_NEAR(clock.now(), 10.15, 1e-9);  // runs on from the last pose it could date
}

TEST(StepClock, ABackwardJumpDuringAStallKeepsTheTimeRunning) {
  StepClock clock(0.1);
  double steady = 0.0;
  for (int k = 0; k < 30; ++k, steady += 0.01) clock.notePose(100.0, steady, false);
  ASSERT_TRUE(clock.stalled());
  const double t = clock.now();
  EXPECT_NEAR(clock.update(40.0, steady), t, 1e-9);  // a bag restarted
  EXPECT_FALSE(clock.stalled());
  EXPECT_EQ(clock.backwardJumps(), 1);
  EXPECT_NEAR(clock.update(40.25, steady + 0.25), t + 0.25, 1e-9);
}

}  // namespace
}  // namespace cbf_teleop
