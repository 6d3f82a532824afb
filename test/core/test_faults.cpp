// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
// The mocap and clock faults of test/ros/fault_*.test with exact timing: rectifier_node's
// pipeline (StepClock → SupervisedRectifier) stepped at 100 Hz with mocap at 100 Hz and the
// gamepad at 50 Hz, with the shipped timeouts (config/rectifier.yaml through scenarios.h).
// Every command of every step is checked to be finite and in range.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdint>

#include "cbf_teleop/core/attitude_map.h"
#include "cbf_teleop/core/step_clock.h"
#include "cbf_teleop/core/supervised_rectifier.h"
#include "cbf_teleop/core/thrust_map.h"
#include "scenarios.h"

namespace cbf_teleop {
namespace {

constexpr double kDt = 0.01;
constexpr double kDeg = M_PI / 180.0;

class Faults : public ::testing::Test {
 protected:
  Faults()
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

// A dropout, and a driver that repeats its last message (same stamp: "not newer"), are the same
// fault: the pose is lost pose_timeout_s (0.1 s) after the last accepted stamp, the open-loop
// descent lasts descent_duration_s (2.5 s), then the node is DISARMED and arms again.
TEST_F(Faults, DropoutAndFrozenDriverLoseThePoseAfterExactlyPoseTimeout) {
  for (bool frozen : {false, true}) {
    armAndHover();
    const double last_stamp_s = clock_s_ - kDt;
    const double lost_after_s = secondsUntilModeLeaves(FlightMode::kArmed, 1.0, [&] {
      if (frozen) {
        EXPECT_EQ(pose(last_stamp_s, hover_), PoseCheck::kNotNewer);
      }
    });
    // The step at age 0.11 s is the first with age > 0.1 s.
    EXPECT_NEAR(lost_after_s, 0.1, kDt + 1e-9) << frozen;
    EXPECT_EQ(core_.supervisor().decision().cause, FailsafeCause::kPoseLost);
    const double descent_s = secondsUntilModeLeaves(FlightMode::kFailsafe, 5.0, [] {});
    EXPECT_NEAR(descent_s, 2.5, kDt + 1e-9) << frozen;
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
  EXPECT_NEAR(lost_after_s, 0.1, kDt + 1e-9);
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
  // Pose lost, then the clock jumps back again in the middle of the open-loop descent: the
  // descent still ends descent_duration_s (2.5 s) of step time after it began.
  EXPECT_NEAR(secondsUntilModeLeaves(FlightMode::kArmed, 1.0, [] {}), 0.1, kDt + 1e-9);
  double descent_s = 0.0;
  for (; descent_s < 5.0 && core_.supervisor().mode() == FlightMode::kFailsafe; descent_s += kDt) {
    if (std::fabs(descent_s - 1.0) < kDt / 2) clock_s_ -= 30.0;
    tick(hover_sticks_, false);
  }
  EXPECT_NEAR(descent_s, 2.5, 2 * kDt + 1e-9);
  EXPECT_EQ(core_.supervisor().mode(), FlightMode::kDisarmed);
  EXPECT_EQ(clock_.backwardJumps(), 2);
}

}  // namespace
}  // namespace cbf_teleop
