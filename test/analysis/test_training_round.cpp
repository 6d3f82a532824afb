// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
// RoundTracker: a round is an arming; GIVEN hand-made steps with known values THEN the round's
// figures are exactly what they should be (overrides above the threshold, zero-order-hold times,
// engagement, failsafes, how it ended); GIVEN a closed-loop flight THEN its eq. (21) is the one
// the SupervisedRectifier reports.
#include <gtest/gtest.h>

#include <cmath>
#include <type_traits>
#include <vector>

#include "cbf_teleop/analysis/flight_analysis.h"
#include "cbf_teleop/analysis/training_round.h"
#include "cbf_teleop/sim/closed_loop.h"
#include "flight_day.h"

namespace cbf_teleop {
namespace {

/// A box z ∈ [0.6, 1.0] seen as two half-spaces: floor (h = z − 0.6) and ceiling (h = 1 − z).
std::vector<NamedBarrier> floorAndCeiling() {
  std::vector<NamedBarrier> b(2);
  b[0].name = "floor";
  b[0].barrier = Barrier::halfSpace(Eigen::Vector3d::UnitZ(), 0.6);
  b[1].name = "ceiling";
  b[1].barrier = Barrier::halfSpace(-Eigen::Vector3d::UnitZ(), -1.0);
  return b;
}

RoundParams params() {
  RoundParams p;
  p.override_threshold_mps2 = 0.2;
  p.airborne_above_arming_m = 0.05;
  p.entry_margin_m = 0.05;
  return p;
}

/// Builds SupervisedSteps by hand.
class Steps {
 public:
  /// A step at t_s [s] in `mode`, the estimate at height z_m, pose fresh; with a rectifier
  /// result whose û − u has length `deviation_mps2` when `rectified`.
  const SupervisedStep& make(double t_s, FlightMode mode, double z_m, bool rectified,
                             double deviation_mps2 = 0.0) {
    decision_ = SupervisorDecision();
    decision_.mode = mode;
    decision_.pose_fresh = true;
    result_ = RectifierResult();
    result_.u_mps2 = Eigen::Vector3d(0.1, 0.0, 0.0);
    result_.u_hat_mps2 = result_.u_mps2 + Eigen::Vector3d(0.0, deviation_mps2, 0.0);
    result_.rectified.roll_rad = 0.01 * deviation_mps2;
    step_ = SupervisedStep();
    step_.t_s = t_s;
    step_.estimator_initialized = true;
    step_.pose_age_s = 0.0;
    step_.state.position_m = Eigen::Vector3d(0.0, 0.0, z_m);
    step_.just_armed = false;
    step_.rectified = rectified;
    step_.decision = &decision_;
    step_.result = rectified ? &result_ : nullptr;
    return step_;
  }
  SupervisedStep& step() { return step_; }
  SupervisorDecision& decision() { return decision_; }
  void addEvent(SupervisorEvent e) { decision_.events[decision_.num_events++].event = e; }

 private:
  SupervisorDecision decision_;
  RectifierResult result_;
  SupervisedStep step_;
};

TEST(RoundParams, ValidatesEachKey) {
  EXPECT_TRUE(params().validate().empty());
  RoundParams p;
  const std::vector<std::string> e = p.validate();
  ASSERT_EQ(e.size(), 3u);
  EXPECT_EQ(e[0], "override_threshold_mps2: must be in (0, 10]");
  EXPECT_EQ(e[1], "airborne_above_arming_m: must be in (0, 1]");
  EXPECT_EQ(e[2], "entry_margin_m: must be in (0, 0.5]");
  p = params();
  p.override_threshold_mps2 = std::nan("");
  EXPECT_EQ(p.validate().size(), 1u);
}

TEST(RoundTracker, NothingBeforeArming) {
  RoundTracker tracker(params(), floorAndCeiling());
  Steps s;
  EXPECT_EQ(tracker.add(s.make(0.0, FlightMode::kDisarmed, 0.0, false)), RoundUpdate::kNone);
  EXPECT_FALSE(tracker.running());
  EXPECT_EQ(tracker.stats().round, 0u);
  EXPECT_FALSE(tracker.finish(RoundEnd::kStopped));
}

// GIVEN an arming on the floor, a climb into the box, steps overridden by 0.1 (below the
// threshold) and 0.5 m/s², a dip 3 cm below the floor and a disarm, THEN every figure is exact.
TEST(RoundTracker, ScoresOneRoundExactly) {
  RoundTracker tracker(params(), floorAndCeiling());
  Steps s;
  s.make(10.0, FlightMode::kArmed, 0.0, true, 0.0);
  s.step().just_armed = true;
  EXPECT_EQ(tracker.add(s.step()), RoundUpdate::kStarted);
  EXPECT_TRUE(tracker.running());
  // Below the floor (h = −0.6): not engaged yet, so no excursion counts.
  EXPECT_EQ(tracker.add(s.make(10.5, FlightMode::kArmed, 0.03, true, 0.1)), RoundUpdate::kNone);
  // Through the floor (h = 0.01): engaged, but not yet entered: no closest approach of 1 cm.
  EXPECT_EQ(tracker.add(s.make(10.75, FlightMode::kArmed, 0.61, true, 0.1)), RoundUpdate::kNone);
  EXPECT_EQ(tracker.add(s.make(11.0, FlightMode::kArmed, 0.8, true, 0.5)), RoundUpdate::kNone);
  EXPECT_EQ(tracker.add(s.make(12.0, FlightMode::kArmed, 0.57, true, 0.5)), RoundUpdate::kNone);
  EXPECT_EQ(tracker.add(s.make(12.5, FlightMode::kArmed, 0.7, true, 0.0)), RoundUpdate::kNone);
  s.make(13.0, FlightMode::kDisarmed, 0.7, false);
  s.addEvent(SupervisorEvent::kDisarmedByButton);
  EXPECT_EQ(tracker.add(s.step()), RoundUpdate::kEnded);
  EXPECT_FALSE(tracker.running());

  const RoundStats& r = tracker.stats();
  EXPECT_EQ(r.round, 1u);
  EXPECT_EQ(r.end, RoundEnd::kDisarmed);
  EXPECT_DOUBLE_EQ(r.start_s, 10.0);
  EXPECT_DOUBLE_EQ(r.end_s, 13.0);
  EXPECT_DOUBLE_EQ(r.durationS(), 3.0);
  EXPECT_DOUBLE_EQ(r.armed_s, 3.0);
  // Airborne (z > 0.05 above the arming height 0) from 10.75 to 13.0; 0.03 at 10.5 is not.
  EXPECT_DOUBLE_EQ(r.airborne_s, 2.25);
  EXPECT_EQ(r.steps, 7);
  EXPECT_EQ(r.rectified_steps, 6);
  EXPECT_EQ(r.overridden_steps, 2);  // 0.5 twice; 0.1 is below the 0.2 threshold
  EXPECT_DOUBLE_EQ(r.overriddenShare(), 2.0 / 6.0);
  EXPECT_NEAR(r.meanDeviationMps2(), (0.1 + 0.1 + 0.5 + 0.5) / 6.0, 1e-12);
  EXPECT_NEAR(r.max_deviation_mps2, 0.5, 1e-12);
  // eq. (21) on the acceleration, zero-order hold over 2.5 s: 0.1² for 0.5 s, 0.5² for 1.5 s.
  EXPECT_NEAR(r.expertise.acceleration_m2ps4, (0.01 * 0.5 + 0.25 * 1.5) / 2.5, 1e-12);
  EXPECT_DOUBLE_EQ(r.expertise.duration_s, 2.5);
  ASSERT_EQ(r.num_constraints, 2);
  const ConstraintRound& floor = r.constraints[0];
  EXPECT_TRUE(floor.engaged);
  EXPECT_NEAR(floor.min_h, -0.03, 1e-12);
  EXPECT_NEAR(floor.deepestExcursion(), 0.03, 1e-12);
  EXPECT_DOUBLE_EQ(floor.min_h_t_s, 2.0);
  EXPECT_DOUBLE_EQ(floor.time_in_violation_s, 0.5);  // from 12.0 to 12.5
  EXPECT_TRUE(floor.entered);
  const ConstraintRound& ceiling = r.constraints[1];
  EXPECT_TRUE(ceiling.engaged);  // h = 1 on the floor
  EXPECT_NEAR(ceiling.min_h, 0.2, 1e-12);
  EXPECT_DOUBLE_EQ(ceiling.deepestExcursion(), 0.0);
  EXPECT_EQ(r.totalFailsafes(), 0);
}

TEST(RoundTracker, StaleOrMissingPoseIsNotJudged) {
  RoundTracker tracker(params(), floorAndCeiling());
  Steps s;
  s.make(0.0, FlightMode::kArmed, 0.8, true);
  s.step().just_armed = true;
  tracker.add(s.step());
  s.make(1.0, FlightMode::kFailsafe, 0.1, false);
  s.decision().pose_fresh = false;  // the estimate coasts: not evidence of an excursion
  tracker.add(s.step());
  EXPECT_NEAR(tracker.stats().constraints[0].min_h, 0.2, 1e-12);
  EXPECT_DOUBLE_EQ(tracker.stats().constraints[0].time_in_violation_s, 0.0);
}

// GIVEN a joystick-lost failsafe that recovers and a pose-lost one that descends and disarms,
// THEN both are counted in the one round, and it ended as the descent did.
TEST(RoundTracker, FailsafesBelongToTheRound) {
  RoundTracker tracker(params(), floorAndCeiling());
  Steps s;
  s.make(0.0, FlightMode::kArmed, 0.8, true);
  s.step().just_armed = true;
  tracker.add(s.step());
  s.make(1.0, FlightMode::kFailsafe, 0.8, true);
  s.addEvent(SupervisorEvent::kFailsafeJoystickLost);
  EXPECT_EQ(tracker.add(s.step()), RoundUpdate::kNone);
  s.make(2.0, FlightMode::kArmed, 0.8, true);
  s.addEvent(SupervisorEvent::kJoystickRecovered);
  EXPECT_EQ(tracker.add(s.step()), RoundUpdate::kNone);
  s.make(3.0, FlightMode::kFailsafe, 0.8, false);
  s.addEvent(SupervisorEvent::kFailsafePoseLost);
  tracker.add(s.step());
  s.make(5.0, FlightMode::kDisarmed, 0.0, false);
  s.addEvent(SupervisorEvent::kDescentFinished);
  EXPECT_EQ(tracker.add(s.step()), RoundUpdate::kEnded);
  const RoundStats& r = tracker.stats();
  EXPECT_EQ(r.failsafes[static_cast<int>(FailsafeCause::kJoystickLost)], 1);
  EXPECT_EQ(r.failsafes[static_cast<int>(FailsafeCause::kPoseLost)], 1);
  EXPECT_EQ(r.totalFailsafes(), 2);
  EXPECT_EQ(r.end, RoundEnd::kDescentFinished);
  EXPECT_DOUBLE_EQ(r.armed_s, 2.0);  // [0, 1) and [2, 3)
  // Only ARMED rectified steps count for overrides and eq. (21).
  EXPECT_EQ(r.rectified_steps, 2);
}

TEST(RoundTracker, EachEndingIsNamed) {
  struct Case {
    FlightMode mode;
    SupervisorEvent event;
    RoundEnd end;
  };
  const Case cases[] = {
      {FlightMode::kEmergency, SupervisorEvent::kEmergency, RoundEnd::kEmergency},
      {FlightMode::kDisarmed, SupervisorEvent::kLanded, RoundEnd::kLanded},
      {FlightMode::kDisarmed, SupervisorEvent::kDescentTimedOut, RoundEnd::kDescentTimedOut},
      {FlightMode::kDisarmed, SupervisorEvent::kLinkBack, RoundEnd::kLinkBack},
      {FlightMode::kDisarmed, SupervisorEvent::kDisarmedByButton, RoundEnd::kDisarmed},
  };
  for (const Case& c : cases) {
    RoundTracker tracker(params(), floorAndCeiling());
    Steps s;
    s.make(0.0, FlightMode::kArmed, 0.8, true);
    s.step().just_armed = true;
    tracker.add(s.step());
    s.make(0.01, c.mode, 0.8, false);
    s.addEvent(c.event);
    EXPECT_EQ(tracker.add(s.step()), RoundUpdate::kEnded);
    EXPECT_EQ(tracker.stats().end, c.end) << toString(c.end);
    EXPECT_STRNE(toString(c.end), "unknown");
  }
}

TEST(RoundTracker, ArmingAgainWithoutDisarmEndsTheOldRoundStopped) {
  RoundTracker tracker(params(), floorAndCeiling());
  Steps s;
  s.make(0.0, FlightMode::kArmed, 0.8, true, 1.0);
  s.step().just_armed = true;
  tracker.add(s.step());
  tracker.add(s.make(1.0, FlightMode::kArmed, 0.8, true, 1.0));
  s.make(2.0, FlightMode::kArmed, 0.8, true, 0.0);
  s.step().just_armed = true;
  EXPECT_EQ(tracker.add(s.step()), RoundUpdate::kRestarted);
  EXPECT_EQ(tracker.previous().round, 1u);
  EXPECT_EQ(tracker.previous().end, RoundEnd::kStopped);
  EXPECT_EQ(tracker.previous().overridden_steps, 2);
  EXPECT_EQ(tracker.stats().round, 2u);
  EXPECT_EQ(tracker.stats().overridden_steps, 0);
  EXPECT_TRUE(tracker.finish(RoundEnd::kStopped));
  EXPECT_EQ(tracker.stats().end, RoundEnd::kStopped);
}

TEST(RoundStats, IsTriviallyCopyable) {
  // The training log copies it through a lock-free queue between threads.
  EXPECT_TRUE(std::is_trivially_copyable<RoundStats>::value);
}

// GIVEN a novice's closed-loop flight in the box THEN the tracker sees one round that ends with
// the pilot's disarm, with the eq. (21) the rectifier's own accumulator reported, and its
// closest approaches are those of the estimate the rectifier flew on.
TEST(RoundTracker, ScoresAClosedLoopFlightAsTheRectifierDoes) {
  ClosedLoopConfig c = test::flightDayConfig("box", PilotProfile::kNovice, 3);
  c.pilot.duration_s = 25.0;
  c.duration_s = 40.0;
  RoundTracker tracker(params(), c.barriers);
  int started = 0, ended = 0;
  std::vector<double> min_h(c.barriers.size(), 1e9);
  bool in_round = false;
  std::vector<bool> engaged(c.barriers.size(), false), entered(c.barriers.size(), false);
  const FlightSummary summary = runClosedLoop(c, [&](const ClosedLoopStep& step) {
    const RoundUpdate u = tracker.add(*step.supervised);
    started += u == RoundUpdate::kStarted ? 1 : 0;
    ended += u == RoundUpdate::kEnded ? 1 : 0;
    if (u == RoundUpdate::kStarted) in_round = true;
    if (in_round && step.decision->pose_fresh) {
      for (std::size_t i = 0; i < c.barriers.size(); ++i) {
        const double h = barrierValueAt(c.barriers[i].barrier, step.supervised->state);
        engaged[i] = engaged[i] || h >= 0.0;
        entered[i] = entered[i] || (engaged[i] && h >= 0.05);
        if (entered[i] || (engaged[i] && h < 0.0)) min_h[i] = std::min(min_h[i], h);
      }
    }
    if (u == RoundUpdate::kEnded) in_round = false;
  });
  EXPECT_EQ(started, 1);
  EXPECT_EQ(ended, 1);
  const RoundStats& r = tracker.stats();
  EXPECT_EQ(r.end, RoundEnd::kDisarmed);
  EXPECT_GT(r.rectified_steps, 1000);
  EXPECT_EQ(r.rectified_steps, summary.steps);
  EXPECT_DOUBLE_EQ(r.expertise.acceleration_m2ps4, summary.expertise.acceleration_m2ps4);
  EXPECT_DOUBLE_EQ(r.expertise.roll_rad2, summary.expertise.roll_rad2);
  EXPECT_GT(r.expertise.acceleration_m2ps4, 0.0);
  EXPECT_GT(r.overridden_steps, 0);
  EXPECT_LE(r.overridden_steps, summary.overridden_steps);  // a threshold, not any change
  EXPECT_GT(r.airborne_s, 15.0);
  EXPECT_LE(r.airborne_s, r.durationS());
  for (std::size_t i = 0; i < c.barriers.size(); ++i) {
    EXPECT_EQ(r.constraints[i].engaged, engaged[i]) << c.barriers[i].name;
    if (entered[i]) {
      EXPECT_DOUBLE_EQ(r.constraints[i].min_h, min_h[i]) << c.barriers[i].name;
    }
  }
}

}  // namespace
}  // namespace cbf_teleop
