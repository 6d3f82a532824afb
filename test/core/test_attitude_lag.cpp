// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
// GIVEN a vehicle whose horizontal acceleration follows the commanded one through a dead time and
// a first-order lag, whose heading turns at the commanded yaw rate and whose thrust follows the
// motors' lag,
// WHEN LagPredictor predicts from the measured attitude with the commands in flight,
// THEN the prediction is the closed-form response of that model: a step, a measured tilt that
// decays, a measurement some time old, a heading that turns the realised acceleration, and the
// thrust acting now.
#include "cbf_teleop/core/attitude_lag.h"

#include <gtest/gtest.h>

#include <cmath>

namespace cbf_teleop {
namespace {

LagTiming timing() {
  LagTiming t;
  t.radio_latency_s = 0.01;
  t.attitude_dead_time_s = 0.02;
  t.attitude_time_constant_s = 0.1;
  t.motor_time_constant_s = 0.03;
  t.yaw_rate_time_constant_s = 0.0;
  return t;
}

TEST(LagPredictor, AStepCommandIsRealisedAfterTheDelayThroughTheLag) {
  const LagTiming lag = timing();
  LagPredictor predictor;
  predictor.push(0.0, Eigen::Vector2d(1.0, -2.0), 0.0, 0.0, 0.0);
  LagStart start;
  start.velocity_mps = Eigen::Vector3d(0.5, 0.0, 0.0);
  const double horizon = 0.3, tau = lag.attitude_time_constant_s;
  const LagPrediction p = predictor.predict(start, lag, horizon, 0.0, 0.0);
  // b(t) = b_cmd·(1 − e^(−(t−d)/τ)) after d = radio latency + dead time.
  const double s = horizon - lag.radio_latency_s - lag.attitude_dead_time_s;
  const double e = std::exp(-s / tau);
  const double dv = s - tau * (1.0 - e);
  const double dp = 0.5 * s * s - tau * s + tau * tau * (1.0 - e);
  EXPECT_NEAR(p.velocity_mps.x(), 0.5 + dv, 2e-4);
  EXPECT_NEAR(p.velocity_mps.y(), -2.0 * dv, 4e-4);
  EXPECT_NEAR(p.position_m.x(), 0.5 * horizon + dp, 2e-5);
  EXPECT_NEAR(p.position_m.y(), -2.0 * dp, 4e-5);
  EXPECT_NEAR(p.acceleration_mps2.x(), 1.0 - e, 1e-9);
  EXPECT_NEAR(p.acceleration_mps2.y(), -2.0 * (1.0 - e), 1e-9);
}

TEST(LagPredictor, TheMeasuredTiltIsWhereTheLagStartsAndItsAgeIsCaughtUp) {
  // No command sent: the measured acceleration decays towards zero through the lag.
  const LagTiming lag = timing();
  const double tau = lag.attitude_time_constant_s, horizon = 0.2;
  LagPredictor predictor;
  LagStart start;
  start.horizontal_mps2 = Eigen::Vector2d(2.0, 0.0);
  const LagPrediction fresh = predictor.predict(start, lag, horizon, 0.0, 0.0);
  EXPECT_NEAR(fresh.velocity_mps.x(), 2.0 * tau * (1.0 - std::exp(-horizon / tau)), 2e-4);
  // The same attitude measured 0.05 s ago has decayed by e^(−0.05/τ) by now.
  start.attitude_age_s = 0.05;
  const LagPrediction old = predictor.predict(start, lag, horizon, 0.0, 0.0);
  EXPECT_NEAR(old.velocity_mps.x(),
              2.0 * std::exp(-0.05 / tau) * tau * (1.0 - std::exp(-horizon / tau)), 2e-4);
  EXPECT_LT(old.velocity_mps.x(), fresh.velocity_mps.x());
}

TEST(LagPredictor, TheRealisedAccelerationTurnsWithTheHeading) {
  // A steady body-frame acceleration while the heading turns at ω: in the world it rotates.
  const LagTiming lag = timing();
  const double omega = 2.0, horizon = 0.25, lead = 0.1;
  LagPredictor predictor;
  predictor.push(-1.0, Eigen::Vector2d(1.0, 0.0), 0.0, 0.0, omega);
  LagStart start;
  start.horizontal_mps2 = Eigen::Vector2d(1.0, 0.0);
  start.yaw_rate_radps = omega;
  const LagPrediction p = predictor.predict(start, lag, horizon, 0.0, lead);
  EXPECT_NEAR(p.yaw_rad, omega * (horizon + lead), 1e-9);
  EXPECT_NEAR(p.acceleration_mps2.x(), std::cos(omega * horizon), 1e-9);
  EXPECT_NEAR(p.acceleration_mps2.y(), std::sin(omega * horizon), 1e-9);
  EXPECT_NEAR(p.velocity_mps.x(), std::sin(omega * horizon) / omega, 1e-5);
  EXPECT_NEAR(p.velocity_mps.y(), (1.0 - std::cos(omega * horizon)) / omega, 1e-5);
  // Without the turn the velocity would point along x only.
  LagPredictor still;
  still.push(-1.0, Eigen::Vector2d(1.0, 0.0), 0.0, 0.0, 0.0);
  start.yaw_rate_radps = 0.0;
  EXPECT_NEAR(still.predict(start, lag, horizon, 0.0, lead).velocity_mps.y(), 0.0, 1e-12);
}

TEST(LagPredictor, TheVerticalAccelerationFollowsTheMotorLagWithTheBias) {
  const LagTiming lag = timing();
  const double tau = lag.motor_time_constant_s, horizon = 0.1;
  LagPredictor predictor;
  predictor.push(0.0, Eigen::Vector2d::Zero(), 1.5, 0.0, 0.0);
  LagStart start;
  start.bias_mps2 = Eigen::Vector3d(0.0, 0.0, -0.5);
  const LagPrediction p = predictor.predict(start, lag, 0.0, horizon, 0.0);
  const double s = horizon - lag.radio_latency_s;
  const double dv = 1.5 * (s - tau * (1.0 - std::exp(-s / tau))) - 0.5 * horizon;
  EXPECT_NEAR(p.velocity_mps.z(), dv, 2e-4);
  EXPECT_NEAR(p.acceleration_mps2.z(), 1.5 * (1.0 - std::exp(-s / tau)) - 0.5, 1e-9);
}

TEST(LagPredictor, TheThrustActingNowIsTheSentOneThroughLatencyAndMotorLag) {
  const LagTiming lag = timing();
  LagPredictor predictor;
  const double thrust_n = 0.3;
  predictor.push(0.0, Eigen::Vector2d::Zero(), 0.0, thrust_n, 0.0);
  for (int k = 0; k <= 20; ++k) {
    const double t = 0.01 * k;
    const double expected =
        t <= lag.radio_latency_s
            ? 0.0
            : thrust_n * (1.0 - std::exp(-(t - lag.radio_latency_s) / lag.motor_time_constant_s));
    EXPECT_NEAR(predictor.thrustAt(t, lag), expected, 1e-12) << "t " << t;
  }
}

TEST(LagPredictor, ResetForgetsTheCommandsAndAFullRingHoldsTheOldest) {
  const LagTiming lag = timing();
  LagPredictor predictor;
  for (int k = 0; k < 2 * LagPredictor::kCapacity; ++k) {
    predictor.push(0.001 * k, Eigen::Vector2d(1.0, 0.0), 0.0, 0.0, 0.0);
  }
  EXPECT_EQ(predictor.size(), LagPredictor::kCapacity);
  LagStart start;
  start.t_s = 0.001 * (2 * LagPredictor::kCapacity - 1);
  start.horizontal_mps2 = Eigen::Vector2d(1.0, 0.0);
  // Measured longer ago than the ring reaches back: every command said 1 m/s², so the lag stays
  // there; a time before the oldest kept entry is not taken as "nothing sent yet".
  start.attitude_age_s = 0.6;
  const LagPrediction full = predictor.predict(start, lag, 0.5, 0.0, 0.0);
  EXPECT_NEAR(full.acceleration_mps2.x(), 1.0, 1e-12);
  predictor.reset();
  EXPECT_EQ(predictor.size(), 0);
  const LagPrediction empty = predictor.predict(start, lag, 0.5, 0.0, 0.0);
  EXPECT_LT(empty.acceleration_mps2.x(), 0.01);
}

}  // namespace
}  // namespace cbf_teleop
