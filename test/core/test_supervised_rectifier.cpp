// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
// SupervisedRectifier is the one pipeline rectifier_node, rectifier_replay and the lock-step
// closed loop fly through. These tests pin what it adds to its parts: how joystick readings
// between two steps are merged, that invalid ones are ignored, the given-estimate path of a
// replay, the expertise over ARMED steps and resetSupervision().
#include "cbf_teleop/core/supervised_rectifier.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include "cbf_teleop/core/thrust_map.h"
#include "scenarios.h"

namespace cbf_teleop {
namespace {

constexpr double kDt = 0.01;

class SupervisedRectifierTest : public ::testing::Test {
 protected:
  SupervisedRectifierTest()
      : core_(test::crazyflieRectifier(AttitudeModel::kExact, true), test::scenarioBarriers("box"),
              test::estimatorParams(), test::supervisorParams(), test::kLatencyCompensation_s),
        mapping_(xbox360Mapping()) {}

  JoystickReading reading(const CrazyflieCommand& sticks, bool arm, bool disarm = false,
                          bool emergency = false) const {
    std::array<float, 8> axes;
    std::array<std::int32_t, 11> buttons;
    EXPECT_TRUE(encodeJoystick(mapping_, sticks, arm, disarm, emergency, axes.data(), 8,
                               buttons.data(), 11));
    return mapJoystick(mapping_, axes.data(), 8, buttons.data(), 11);
  }

  // A vehicle hovering at `position` as mocap sees it (a pose per step).
  void pose(const Eigen::Vector3d& position) {
    EXPECT_EQ(core_.addPose(t_, position, Eigen::Quaterniond::Identity(), t_),
              PoseCheck::kAccepted);
  }

  const SupervisedStep& step() {
    const SupervisedStep& s = core_.step(t_);
    t_ += kDt;
    return s;
  }

  // Poses and an idle gamepad until the estimator is initialised and the buttons have a
  // baseline; DISARMED throughout.
  void settle() {
    for (int i = 0; i < 5; ++i) {
      pose(hover_);
      EXPECT_TRUE(core_.receiveJoystick(reading(kIdle, false), t_));
      EXPECT_EQ(step().decision->mode, FlightMode::kDisarmed);
    }
  }

  // Arms with a press and release that both arrive between two steps.
  const SupervisedStep& arm() {
    pose(hover_);
    EXPECT_TRUE(core_.receiveJoystick(reading(kIdle, true), t_));
    EXPECT_TRUE(core_.receiveJoystick(reading(kIdle, false), t_));
    return step();
  }

  static constexpr CrazyflieCommand kIdle{0.0, 0.0, 0.0, 0.0};
  SupervisedRectifier core_;
  JoystickMapping mapping_;
  double t_ = 10.0;
  Eigen::Vector3d hover_{0.0, 0.0, 0.8};
};

TEST_F(SupervisedRectifierTest, AnArmPressShorterThanAStepStillArms) {
  settle();
  const SupervisedStep& s = arm();
  EXPECT_TRUE(s.just_armed);
  EXPECT_EQ(s.decision->mode, FlightMode::kArmed);
  EXPECT_TRUE(s.rectified);
  ASSERT_NE(s.result, nullptr);
  EXPECT_TRUE(s.estimator_initialized);
  EXPECT_NEAR(s.state.position_m.z(), 0.8, 1e-6);
}

TEST_F(SupervisedRectifierTest, AnEmergencyPressShorterThanAStepIsNotLost) {
  settle();
  arm();
  pose(hover_);
  ASSERT_TRUE(core_.receiveJoystick(reading(kIdle, false, false, true), t_));
  ASSERT_TRUE(core_.receiveJoystick(reading(kIdle, false), t_));
  const SupervisedStep& s = step();
  EXPECT_EQ(s.decision->mode, FlightMode::kEmergency);
  EXPECT_EQ(s.decision->command.thrust_pwm, 0.0);
  EXPECT_FALSE(s.rectified);
  EXPECT_EQ(s.result, nullptr);
}

TEST_F(SupervisedRectifierTest, InvalidReadingsAreIgnoredAndTheJoystickGoesStale) {
  settle();
  arm();
  JoystickReading bad = reading(kIdle, false);
  bad.valid = false;
  // Only invalid messages: the last valid one ages out after joy_timeout_s (0.5 s), then the
  // joystick-lost failsafe takes over.
  FlightMode mode = FlightMode::kArmed;
  double lost_after_s = -1.0;
  for (double elapsed = 0.0; elapsed < 1.0 && lost_after_s < 0.0; elapsed += kDt) {
    pose(hover_);
    EXPECT_FALSE(core_.receiveJoystick(bad, t_));
    mode = step().decision->mode;
    if (mode != FlightMode::kArmed) lost_after_s = elapsed;
  }
  EXPECT_EQ(mode, FlightMode::kFailsafe);
  EXPECT_GT(lost_after_s, 0.45);
  EXPECT_LT(lost_after_s, 0.55);
}

// B in a message with broken sticks reaches the supervisor, alone or between
// two valid messages of the same step.
TEST_F(SupervisedRectifierTest, AnEmergencyInAnInvalidMessageIsNotDropped) {
  for (bool valid_before : {false, true}) {
    core_.resetSupervision();
    settle();
    arm();
    pose(hover_);
    if (valid_before) {
      ASSERT_TRUE(core_.receiveJoystick(reading(kIdle, false), t_));
    }
    JoystickReading bad = reading(kIdle, false, false, true);
    bad.valid = false;
    bad.error = JoystickError::kNonFiniteAxis;
    EXPECT_FALSE(core_.receiveJoystick(bad, t_));  // still rejected (counted as such)
    const SupervisedStep& s = step();
    EXPECT_EQ(s.decision->mode, FlightMode::kEmergency) << valid_before;
    EXPECT_EQ(s.decision->command.thrust_pwm, 0.0);
  }
}

TEST_F(SupervisedRectifierTest, TheArmButtonOfAnInvalidMessageDoesNotArm) {
  settle();
  JoystickReading bad = reading(kIdle, true);
  bad.valid = false;
  pose(hover_);
  EXPECT_FALSE(core_.receiveJoystick(bad, t_));
  EXPECT_TRUE(core_.receiveJoystick(reading(kIdle, false), t_));
  EXPECT_EQ(step().decision->mode, FlightMode::kDisarmed);
}

// A pose stamped 1 h (or 0.3 s) ahead of the step clock is rejected, and the
// steps, their failsafe timers and the estimate carry on with the poses that follow.
TEST_F(SupervisedRectifierTest, APoseFromTheFutureIsRejectedAndFlightGoesOn) {
  settle();
  arm();
  for (double lead_s : {3600.0, 0.3}) {
    EXPECT_EQ(core_.addPose(t_ + lead_s, hover_, Eigen::Quaterniond::Identity(), t_),
              PoseCheck::kAheadOfClock);
    for (int k = 0; k < 300; ++k) {  // 3 s: longer than pose_timeout_s and descent_duration_s
      pose(hover_);
      EXPECT_TRUE(core_.receiveJoystick(reading(kIdle, false), t_));
      const SupervisedStep& s = step();
      ASSERT_EQ(s.decision->mode, FlightMode::kArmed) << lead_s << " s ahead, step " << k;
      ASSERT_GE(s.pose_age_s, 0.0);
      ASSERT_LT(s.pose_age_s, kDt);
    }
  }
}

TEST_F(SupervisedRectifierTest, AGivenEstimateReplacesTheEstimator) {
  settle();
  GivenEstimate given;
  given.initialized = true;
  given.pose_age_s = 0.004;
  given.state.position_m = Eigen::Vector3d(0.3, -0.2, 1.1);
  given.state.velocity_mps = Eigen::Vector3d(0.1, 0.0, -0.2);
  const SupervisedStep& s = core_.step(t_, &given);
  EXPECT_EQ(s.state.position_m, given.state.position_m);
  EXPECT_EQ(s.state.velocity_mps, given.state.velocity_mps);
  EXPECT_EQ(s.pose_age_s, 0.004);
  // Without it the estimator's own prediction is used.
  const SupervisedStep& e = core_.step(t_ + kDt);
  EXPECT_NEAR(e.state.position_m.z(), 0.8, 1e-6);
  EXPECT_NEAR(e.pose_age_s, 2 * kDt, 1e-9);  // the last pose was at the step before
}

TEST_F(SupervisedRectifierTest, AGivenEstimateCoastsAsTheEstimatorWould) {
  // A replay on the recorded estimate: the state is marked coasting, with the margin, from its
  // pose age and the latency compensation (0.01 s) as StateEstimator::predict() marks it.
  settle();
  GivenEstimate given;
  given.initialized = true;
  given.state.position_m = Eigen::Vector3d(0.3, -0.2, 0.8);
  given.pose_age_s = 0.05;
  EXPECT_FALSE(core_.step(t_, &given).state.coasting);
  given.pose_age_s = 0.3;
  const SupervisedStep& s = core_.step(t_ + kDt, &given);
  EXPECT_TRUE(s.state.coasting);
  EXPECT_EQ(s.state.barrier_margin_m, core_.estimator().coastMarginM(0.31));
  EXPECT_GT(s.state.barrier_margin_m, 0.0);

  // A recording that has the node's own coasting flag and margin flies them as they are: the
  // node summed the same times in another order, and the last bits of the margin move the QP.
  given.coast_given = true;
  given.state.coasting = true;
  given.state.barrier_margin_m = 0.0123;
  const SupervisedStep& recorded = core_.step(t_ + 2 * kDt, &given);
  EXPECT_TRUE(recorded.state.coasting);
  EXPECT_EQ(recorded.state.barrier_margin_m, 0.0123);
}

TEST(SupervisedRectifierCoast, ThroughAGapTheStateCoastsOnTheCommandsSent) {
  // GIVEN an armed vehicle hovering level (the braking model: the horizontal command acts
  // 0.15 s after it is sent), WHEN the poses stop and the pilot rolls 5° (within the coast's
  // tilt cap, far from every wall), THEN beyond coast_after_s (0.1 s) the state coasts on that
  // command: towards −y at g·tan 5°, from 0.15 s after the gap began, tilted 5°, marked coasting
  // with the estimator's margin.
  SupervisedRectifier core(
      test::crazyflieRectifier(AttitudeModel::kExact, true, BarrierModelKind::kBraking),
      test::scenarioBarriers("box", false), test::estimatorParams(), test::supervisorParams(),
      test::kLatencyCompensation_s);
  const JoystickMapping mapping = xbox360Mapping();
  const auto joy = [&](const CrazyflieCommand& sticks, bool arm, double t) {
    std::array<float, 8> axes;
    std::array<std::int32_t, 11> buttons;
    ASSERT_TRUE(
        encodeJoystick(mapping, sticks, arm, false, false, axes.data(), 8, buttons.data(), 11));
    core.receiveJoystick(mapJoystick(mapping, axes.data(), 8, buttons.data(), 11), t);
  };
  const Eigen::Vector3d hover(0.0, 0.0, 0.8);
  const double hover_pwm = thrustToPwm(test::crazyflieThrustMap(), 0.033 * kGravity_mps2);
  double t = 10.0;
  for (int i = 0; i < 10; ++i, t += kDt) {
    core.addPose(t, hover, Eigen::Quaterniond::Identity(), t);
    joy(CrazyflieCommand{}, false, t);
    core.step(t);
  }
  core.addPose(t, hover, Eigen::Quaterniond::Identity(), t);
  joy(CrazyflieCommand{}, true, t);
  ASSERT_EQ(core.step(t).decision->mode, FlightMode::kArmed);
  t += kDt;
  for (int i = 0; i < 100; ++i, t += kDt) {
    core.addPose(t, hover, Eigen::Quaterniond::Identity(), t);
    joy(CrazyflieCommand{0.0, 0.0, 0.0, hover_pwm}, false, t);
    core.step(t);
  }
  const double gap_s = t;
  const double roll_rad = 5.0 * M_PI / 180.0;
  const double a_y = -kGravity_mps2 * std::tan(roll_rad);
  for (int k = 0; k < 45; ++k, t += kDt) {
    joy(CrazyflieCommand{roll_rad, 0.0, 0.0, hover_pwm}, false, t);
    const SupervisedStep& s = core.step(t);
    ASSERT_EQ(s.decision->mode, FlightMode::kArmed) << k;
    ASSERT_FALSE(s.decision->pilot_tilt_capped) << k;
    const double horizon_s = t + test::kLatencyCompensation_s - (gap_s - kDt);
    if (horizon_s <= 0.1 + 1e-9) continue;
    EXPECT_TRUE(s.state.coasting) << k;
    EXPECT_EQ(s.state.barrier_margin_m, core.estimator().coastMarginM(horizon_s)) << k;
    // The roll was first sent at gap_s; it acts from gap_s + 0.15 s on, in the model's inputs
    // from the step at which it acts, and in the estimate from the next (two steps at most).
    const double acting_s = std::max(0.0, t + test::kLatencyCompensation_s - (gap_s + 0.15));
    EXPECT_NEAR(s.state.velocity_mps.y(), a_y * acting_s, std::fabs(a_y) * 2.0 * kDt + 1e-6) << k;
    EXPECT_NEAR(s.state.velocity_mps.x(), 0.0, 1e-3) << k;
    if (acting_s > 2.0 * kDt) {
      EXPECT_NEAR(s.state.tilt_rad, roll_rad, 1e-3) << k;
    }
  }
}

TEST_F(SupervisedRectifierTest, ExpertiseCountsArmedStepsAndRestartsAtArming) {
  // Full thrust 5 cm below the box's ceiling (z = 1 m): the rectifier overrides.
  hover_ = Eigen::Vector3d(0.0, 0.0, 0.95);
  settle();
  EXPECT_EQ(core_.expertise().value().duration_s, 0.0);
  arm();
  // 150 steps: the post-arm thrust slew (60000 PWM/s) keeps the push below hover for 0.7 s.
  const CrazyflieCommand push{0.0, 0.0, 0.0, 60000.0};
  for (int i = 0; i < 150; ++i) {
    pose(hover_);
    core_.receiveJoystick(reading(push, false), t_);
    step();
  }
  const Expertise e = core_.expertise().value();
  EXPECT_NEAR(e.duration_s, 150 * kDt, 1e-9);
  EXPECT_GT(e.acceleration_m2ps4, 0.0);

  // Disarm, re-arm: the integral starts again.
  pose(hover_);
  core_.receiveJoystick(reading(kIdle, false, true), t_);
  EXPECT_EQ(step().decision->mode, FlightMode::kDisarmed);
  pose(hover_);
  core_.receiveJoystick(reading(kIdle, false), t_);
  step();
  EXPECT_TRUE(arm().just_armed);
  EXPECT_EQ(core_.expertise().value().duration_s, 0.0);
}

TEST_F(SupervisedRectifierTest, ResetSupervisionDisarmsAndForgetsThePendingReading) {
  settle();
  arm();
  pose(hover_);
  core_.receiveJoystick(reading(kIdle, false), t_);
  core_.resetSupervision();
  EXPECT_EQ(core_.supervisor().mode(), FlightMode::kDisarmed);
  // The reading received before the reset is gone, so this step has no joystick message and
  // the fresh supervisor has no button baseline: a press in the next message is not an edge.
  EXPECT_EQ(step().decision->mode, FlightMode::kDisarmed);
  EXPECT_FALSE(arm().just_armed);
  // With the baseline given by preRoll() it is.
  core_.resetSupervision();
  core_.preRoll(t_, reading(kIdle, false), t_);
  EXPECT_TRUE(arm().just_armed);
  EXPECT_TRUE(core_.estimator().initialized());  // kept
}

}  // namespace
}  // namespace cbf_teleop
