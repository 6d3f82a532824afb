// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
// The mocap and clock faults of test/ros/fault_*.test with exact timing: rectifier_node's
// pipeline (StepClock → SupervisedRectifier) stepped at 100 Hz with mocap at 100 Hz and the
// gamepad at 50 Hz, with the shipped timeouts (config/rectifier.yaml through scenarios.h).
// Every command of every step is checked to be finite and in range.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>

#include "cbf_teleop/core/attitude_map.h"
#include "cbf_teleop/core/step_clock.h"
#include "cbf_teleop/core/supervised_rectifier.h"
#include "cbf_teleop/core/thrust_map.h"
#include "scenarios.h"

namespace cbf_teleop {
namespace {

constexpr double kDt = 0.01;
constexpr double kDeg = M_PI / 180.0;

/// What a landing on the model did: how long it ran, when the model's height first fell below
/// landed_height_m (seconds after the landing began, −1 if never), and how it ended.
struct LandingRun {
  double duration_s = -1.0;
  double low_after_s = -1.0;
  SupervisorEvent ended = SupervisorEvent::kArmed;
};

/// rectifier_node's pipeline with a gamepad and a pose source, stepped by hand.
class Rig {
 public:
  Rig()
      : core_(test::crazyflieRectifier(AttitudeModel::kExact, true), test::scenarioBarriers("box"),
              test::estimatorParams(), test::supervisorParams(), test::kLatencyCompensation_s),
        mapping_(xbox360Mapping()) {
    hover_sticks_.thrust_pwm = thrustToPwm(test::crazyflieThrustMap(), 0.033 * kGravity_mps2);
  }

  /// A pose stamped `stamp_s` on the node's ROS clock, as rectifier_node fuses it.
  PoseCheck pose(double stamp_s, const Eigen::Vector3d& position) {
    const double t = clock_.update(clock_s_);
    return core_.addPose(clock_.toStepTime(stamp_s), position, Eigen::Quaterniond::Identity(), t);
  }

  void joy(const CrazyflieCommand& sticks, bool arm = false) {
    std::array<float, 8> axes;
    std::array<std::int32_t, 11> buttons;
    ASSERT_TRUE(
        encodeJoystick(mapping_, sticks, arm, false, false, axes.data(), 8, buttons.data(), 11));
    core_.receiveJoystick(mapJoystick(mapping_, axes.data(), 8, buttons.data(), 11),
                          clock_.update(clock_s_));
  }

  /// One 100 Hz step at the current clock (then the clock advances by kDt).
  const SupervisedStep& step() {
    const SupervisedStep& s = core_.step(clock_.update(clock_s_));
    const CrazyflieCommand& c = s.decision->command;
    EXPECT_TRUE(std::isfinite(c.roll_rad) && std::isfinite(c.pitch_rad) &&
                std::isfinite(c.yaw_rate_radps) && std::isfinite(c.thrust_pwm));
    EXPECT_GE(c.thrust_pwm, 0.0);
    EXPECT_LE(c.thrust_pwm, 60000.0);
    EXPECT_LE(std::fabs(c.roll_rad), 30.0 * kDeg + 1e-9);
    EXPECT_LE(std::fabs(c.pitch_rad), 30.0 * kDeg + 1e-9);
    EXPECT_LE(std::fabs(c.yaw_rate_radps), 200.0 * kDeg + 1e-9);
    clock_s_ += kDt;
    ++k_;
    return s;
  }

  /// One step of normal flight: a pose stamped now + lead_s (none with send_pose false), the
  /// gamepad every other step.
  const SupervisedStep& tick(const CrazyflieCommand& sticks, bool send_pose = true,
                             double lead_s = 0.0) {
    if (send_pose) last_check_ = pose(clock_s_ + lead_s, hover_);
    if (k_ % 2 == 0) joy(sticks);
    return step();
  }

  /// DISARMED → ARMED (an arm press with the thrust stick low), then 0.2 s of hover.
  void armAndHover() {
    for (int i = 0; i < 10; ++i) tick(kIdle);
    pose(clock_s_, hover_);
    joy(kIdle, true);
    ASSERT_EQ(step().decision->mode, FlightMode::kArmed);
    for (int i = 0; i < 20; ++i) ASSERT_EQ(tick(hover_sticks_).decision->mode, FlightMode::kArmed);
  }

  /// Steps (pose_fn decides each step's pose) until the mode changes from `from`; returns the
  /// seconds it took, or −1 after max_s.
  template <typename PoseFn>
  double secondsUntilModeLeaves(FlightMode from, double max_s, PoseFn pose_fn) {
    for (double elapsed = 0.0; elapsed < max_s; elapsed += kDt) {
      pose_fn();
      if (k_ % 2 == 0) joy(hover_sticks_);
      if (step().decision->mode != from) return elapsed;
    }
    return -1.0;
  }

  /// Steps through a landing (pose_fn decides each step's pose) until it ends, at most 10 s.
  template <typename PoseFn>
  LandingRun landOnTheModel(PoseFn pose_fn) {
    LandingRun run;
    for (double elapsed = 0.0; elapsed < 10.0; elapsed += kDt) {
      pose_fn();
      if (k_ % 2 == 0) joy(hover_sticks_);
      const SupervisedStep& s = step();
      if (run.low_after_s < 0.0 &&
          s.state.position_m.z() < test::supervisorParams().landed_height_m) {
        run.low_after_s = elapsed;
      }
      if (s.decision->mode != FlightMode::kFailsafe) {
        run.duration_s = elapsed;
        if (s.decision->num_events > 0) run.ended = s.decision->events[0].event;
        break;
      }
    }
    return run;
  }

  static constexpr CrazyflieCommand kIdle{0.0, 0.0, 0.0, 0.0};
  SupervisedRectifier core_;
  StepClock clock_;
  JoystickMapping mapping_;
  CrazyflieCommand hover_sticks_{0.0, 0.0, 0.0, 0.0};
  Eigen::Vector3d hover_{0.0, 0.0, 0.8};
  double clock_s_ = 1000.0;  ///< The node's ROS clock [s].
  long k_ = 0;
  PoseCheck last_check_ = PoseCheck::kAccepted;
};

class Faults : public ::testing::Test, public Rig {};

// A dropout, and a driver that repeats its last message (same stamp: "not newer"), are the same
// fault. Beyond coast_after_s (0.1 s, the prediction's 10 ms latency compensation included) the
// estimate coasts on the model, ARMED with the pilot's tilt capped; beyond pose_timeout_s
// (0.5 s) the pose-lost landing begins; with no pose at all it ends touchdown_wait_s (3 s) after
// the model's height fell below landed_height_m, DISARMED, and the node arms again.
TEST_F(Faults, DropoutAndFrozenDriverCoastThenLandOnTheModel) {
  for (bool frozen : {false, true}) {
    armAndHover();
    const double last_stamp_s = clock_s_ - kDt;
    const auto no_pose = [&] {
      if (frozen) {
        EXPECT_EQ(pose(last_stamp_s, hover_), PoseCheck::kNotNewer);
      }
    };
    double coasting_after_s = -1.0;
    double lost_after_s = -1.0;
    for (double elapsed = 0.0; elapsed < 1.0 && lost_after_s < 0.0; elapsed += kDt) {
      no_pose();
      if (k_ % 2 == 0) joy(hover_sticks_);
      const SupervisedStep& s = step();
      if (s.state.coasting && coasting_after_s < 0.0) coasting_after_s = elapsed;
      if (s.decision->mode == FlightMode::kArmed) {
        EXPECT_EQ(s.decision->coasting, s.state.coasting);
      } else {
        lost_after_s = elapsed;
      }
    }
    // The step at age 0.09 s predicts 0.1 s ahead: the first coasting step, to within one.
    EXPECT_NEAR(coasting_after_s, 0.095, 0.5 * kDt + 1e-9) << frozen;
    // The step at age 0.51 s is the first with age > 0.5 s.
    EXPECT_NEAR(lost_after_s, 0.5, kDt + 1e-9) << frozen;
    EXPECT_EQ(core_.supervisor().decision().cause, FailsafeCause::kPoseLost);
    const LandingRun landing = landOnTheModel(no_pose);
    EXPECT_EQ(landing.ended, SupervisorEvent::kDescentFinished) << frozen;
    const SupervisorParams p = test::supervisorParams();
    EXPECT_NEAR(landing.duration_s - landing.low_after_s, p.touchdown_wait_s, kDt + 1e-9) << frozen;
    // From 0.8 m to landed_height_m with the speed ramping from landing_speed_mps (it reaches
    // the ramp within a few steps of the 4/s velocity gain): 0.72 = v0·t + r·t²/2.
    const double v0 = p.landing_speed_mps, r = p.landing_speed_ramp_mps2;
    const double descent_s = (-v0 + std::sqrt(v0 * v0 + 2.0 * r * (0.8 - p.landed_height_m))) / r;
    EXPECT_NEAR(landing.low_after_s, descent_s, 0.15) << frozen;
    EXPECT_EQ(core_.supervisor().mode(), FlightMode::kDisarmed);
    core_.resetSupervision();  // as if the pilot came back for another flight
  }
}

// Mocap stamping with another machine's clock: up to max_stamp_lead_s (0.15 s) ahead, or behind
// by less than pose_timeout_s, flies; further ahead every pose is rejected and the pose is lost.
TEST_F(Faults, MocapClockSkew) {
  armAndHover();
  for (double skew_s : {0.149, -0.09, 0.0}) {
    for (int i = 0; i < 300; ++i) {
      const SupervisedStep& s = tick(hover_sticks_, true, skew_s);
      ASSERT_EQ(s.decision->mode, FlightMode::kArmed) << skew_s;
      // Timed at the pose when it leads, but never more than max_stamp_lead_s past the clock.
      ASSERT_LE(s.t_s - clock_.now(), 0.15 + 1e-9) << skew_s;
      ASSERT_GE(s.t_s, clock_.now()) << skew_s;
      // From +0.149 to −0.09 s the stamps step back 0.239 s: "not newer" for that long, while
      // the step time, which a pose ahead of the clock had moved up to 0.149 s ahead, waits.
      if (i >= 30) {
        ASSERT_EQ(last_check_, PoseCheck::kAccepted) << skew_s;
      }
    }
  }
  const double lost_after_s = secondsUntilModeLeaves(FlightMode::kArmed, 1.0, [&] {
    EXPECT_EQ(pose(clock_s_ + 0.151, hover_), PoseCheck::kAheadOfClock);
  });
  EXPECT_NEAR(lost_after_s, 0.5, kDt + 1e-9);
  EXPECT_STREQ(core_.supervisor().decision().events[0].message,
               "failsafe: pose lost (poses rejected: stamps ahead of the clock)");
}

// With the shipped timeouts, a single frame 0.3 s or 1 h ahead is rejected; the
// steps, the poses after it and the gamepad carry on. (Before, the node's step time jumped to
// the frame's stamp: 0.3 s ahead forced a descent and disarm, 1 h ahead locked it.)
TEST_F(Faults, ASingleFrameFromTheFutureChangesNothing) {
  armAndHover();
  for (double lead_s : {0.3, 3600.0}) {
    EXPECT_EQ(pose(clock_s_ + lead_s, hover_), PoseCheck::kAheadOfClock);
    for (int i = 0; i < 300; ++i) {
      const SupervisedStep& s = tick(hover_sticks_);
      ASSERT_EQ(s.decision->mode, FlightMode::kArmed) << lead_s;
      ASSERT_NEAR(s.pose_age_s, 0.0, 1e-9);
      ASSERT_LE(s.decision->joystick_age_s, 2 * kDt + 1e-9);
    }
  }
}

// Unset stamps (0): a single one in flight is "not newer"; a driver that never sets them gives
// one accepted pose and no more, so the estimator never initialises and arming is refused.
TEST_F(Faults, ZeroStamps) {
  for (int i = 0; i < 10; ++i) {
    pose(0.0, hover_);
    if (k_ % 2 == 0) joy(kIdle);
    step();
  }
  pose(0.0, hover_);
  joy(kIdle, true);
  EXPECT_EQ(step().decision->arm_refusal, ArmRefusal::kNoPose);
  core_.resetSupervision();
  for (int i = 0; i < 30; ++i) tick(kIdle);  // stamps now: the gap restarts the filter
  armAndHover();
  EXPECT_EQ(pose(0.0, hover_), PoseCheck::kNotNewer);
  for (int i = 0; i < 100; ++i) ASSERT_EQ(tick(hover_sticks_).decision->mode, FlightMode::kArmed);
}

// ROS time jumping 30 s back (a bag replayed in a loop): the step clock runs on, the poses and
// gamepad messages on the new time base are fused as the continuation, one still stamped on the
// old base is 30 s ahead and rejected, and a failsafe under way keeps its timing.
TEST_F(Faults, ClockJumpingBackwardsNeitherFreezesNorResets) {
  armAndHover();
  const double old_stamp_s = clock_s_ - kDt;
  clock_s_ -= 30.0;
  EXPECT_EQ(pose(old_stamp_s, hover_), PoseCheck::kAheadOfClock);
  for (int i = 0; i < 300; ++i) {
    const SupervisedStep& s = tick(hover_sticks_);
    ASSERT_EQ(s.decision->mode, FlightMode::kArmed);
    ASSERT_NEAR(s.pose_age_s, 0.0, 1e-9);
  }
  EXPECT_EQ(clock_.backwardJumps(), 1);
  // Pose lost, then the clock jumps back again in the middle of the landing: it lands as a
  // twin without the jump does, to within the one step the step clock holds at the jump (its
  // model runs on step time).
  EXPECT_NEAR(secondsUntilModeLeaves(FlightMode::kArmed, 1.0, [] {}), 0.5, kDt + 1e-9);
  double elapsed = 0.0;
  const LandingRun with_jump = landOnTheModel([&] {
    if (std::fabs(elapsed - 1.0) < kDt / 2) clock_s_ -= 30.0;
    elapsed += kDt;
  });
  EXPECT_EQ(clock_.backwardJumps(), 2);
  EXPECT_EQ(core_.supervisor().mode(), FlightMode::kDisarmed);

  Rig twin;
  twin.armAndHover();
  for (int i = 0; i < 300; ++i) twin.tick(twin.hover_sticks_);
  twin.secondsUntilModeLeaves(FlightMode::kArmed, 1.0, [] {});
  const LandingRun without = twin.landOnTheModel([] {});
  EXPECT_EQ(with_jump.ended, SupervisorEvent::kDescentFinished);
  EXPECT_NEAR(with_jump.duration_s, without.duration_s, kDt + 1e-9);
  EXPECT_NEAR(with_jump.low_after_s, without.low_after_s, kDt + 1e-9);
}

// Bursty mocap: a driver that delivers its 100 Hz poses in bursts (every 100 ms the ten poses
// captured since, correctly stamped, the newest 10 ms old on arrival). The age of the newest
// pose then reaches the burst period plus that latency before each burst. The node coasts on
// the model for the steps beyond coast_after_s and never fails safe: the failsafe follows the
// stamps' age (pose_timeout_s), and so does the coast's margin. Slower bursts, every 300 ms,
// coast longer and still fly.
TEST_F(Faults, BurstyMocapCoastsAndNeverFailsSafe) {
  for (int period_steps : {10, 30}) {
    armAndHover();
    long coasting_steps = 0, steps = 0;
    double deepest_margin_m = 0.0;
    for (int i = 1; i <= 3000; ++i) {
      if (i % period_steps == 0) {
        for (int j = period_steps - 1; j >= 0; --j) pose(clock_s_ - kDt - j * kDt, hover_);
      }
      if (k_ % 2 == 0) joy(hover_sticks_);
      const SupervisedStep& s = step();
      ASSERT_EQ(s.decision->mode, FlightMode::kArmed) << period_steps << " step " << i;
      ++steps;
      if (s.state.coasting) ++coasting_steps;
      deepest_margin_m = std::max(deepest_margin_m, s.state.barrier_margin_m);
    }
    // The newest pose is 0.01 s old at a burst and one period old just before the next; the
    // prediction looks 0.01 s further (latency compensation), coasting beyond 0.1 s.
    const double longest_coast_s = period_steps * kDt + 0.01 - 0.1;
    EXPECT_NEAR(deepest_margin_m, 0.5 * 1.0 * longest_coast_s * longest_coast_s, 1e-6)
        << period_steps;
    std::printf("[ bursty ] every %d ms: coasting on %ld of %ld steps, margin up to %.4f m\n",
                period_steps * 10, coasting_steps, steps, deepest_margin_m);
    EXPECT_LT(coasting_steps, steps * (period_steps == 10 ? 0.25 : 0.8)) << period_steps;
    core_.resetSupervision();
  }
}

// Orientation jumps (a yaw flipped by 180°, the body reported upside down) on every other frame
// are rejected by the orientation gate: the node flies on the consistent half at 50 Hz, the yaw
// it maps with and the yaw rate it sends never jump.
TEST_F(Faults, OrientationJumpsEveryOtherFrameAreRejected) {
  const Eigen::Quaterniond flips[] = {
      Eigen::Quaterniond(Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitZ())),
      Eigen::Quaterniond(Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()))};
  for (const Eigen::Quaterniond& flip : flips) {
    armAndHover();
    int rejected = 0;
    for (int i = 0; i < 500; ++i) {
      const double t = clock_.update(clock_s_);
      const bool bad = i % 2 == 0;
      const PoseCheck check = core_.addPose(clock_.toStepTime(clock_s_), hover_,
                                            bad ? flip : Eigen::Quaterniond::Identity(), t);
      if (bad) {
        EXPECT_EQ(check, PoseCheck::kOrientationJump);
        ++rejected;
      } else {
        EXPECT_EQ(check, PoseCheck::kAccepted);
      }
      if (k_ % 2 == 0) joy(hover_sticks_);
      const SupervisedStep& s = step();
      ASSERT_EQ(s.decision->mode, FlightMode::kArmed) << i;
      ASSERT_FALSE(s.state.coasting) << i;
      ASSERT_NEAR(s.state.yaw_rad, 0.0, 1e-9) << i;
      ASSERT_NEAR(s.state.tilt_rad, 0.0, 1e-9) << i;
      ASSERT_NEAR(s.decision->command.yaw_rate_radps, 0.0, 1e-9) << i;
    }
    EXPECT_EQ(rejected, 250);
    core_.resetSupervision();
  }
}

}  // namespace
}  // namespace cbf_teleop
