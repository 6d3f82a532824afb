// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
// GIVEN a double integrator whose acceleration is the commanded one delayed by D,
// WHEN CommandHistory predicts its state D ahead from the commands sent,
// THEN the prediction is the state the vehicle reaches (exact up to rounding), whatever the
// commands, the step times and D; and the command acting now is the one sent D ago.
#include "cbf_teleop/core/command_history.h"

#include <gtest/gtest.h>

#include <random>
#include <vector>

namespace cbf_teleop {
namespace {

struct Sent {
  double t_s;
  Eigen::Vector3d u_mps2;
};

/// The acceleration at time s of a vehicle whose commands arrive `delay` late (zero before the
/// first command arrives), per axis.
double delayedAcceleration(const std::vector<Sent>& sent, double s, double delay, int axis) {
  double a = 0.0;
  for (const Sent& c : sent) {
    if (c.t_s <= s - delay) a = c.u_mps2[axis];
  }
  return a;
}

TEST(CommandHistory, PredictionIsExactForAPureDelayOnADoubleIntegrator) {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> accel(-6.0, 6.0);
  std::uniform_real_distribution<double> step(0.002, 0.02);  // irregular step times
  const double delay_xy = 0.17, delay_z = 0.043;
  CommandHistory history;
  std::vector<Sent> sent;
  double t = 0.0;
  for (int k = 0; k < 200; ++k) {
    const Sent c{t, Eigen::Vector3d(accel(rng), accel(rng), accel(rng))};
    history.push(c.t_s, c.u_mps2);
    sent.push_back(c);
    t += step(rng);
  }
  // Truth: integrate each axis exactly (piecewise constant acceleration) from t to t + D, using
  // only commands sent before t (the ones after it are not known to the prediction and have
  // not arrived by t + D anyway).
  const Eigen::Vector3d p0(0.3, -0.2, 0.8), v0(1.0, -0.5, 0.2);
  Eigen::Vector3d p_pred, v_pred;
  history.predict(t, delay_xy, delay_z, p0, v0, &p_pred, &v_pred);
  const double delays[3] = {delay_xy, delay_xy, delay_z};
  for (int axis = 0; axis < 3; ++axis) {
    double p = p0[axis], v = v0[axis];
    const int n = 200000;
    const double h = delays[axis] / n;
    for (int i = 0; i < n; ++i) {
      const double a = delayedAcceleration(sent, t + (i + 0.5) * h, delays[axis], axis);
      p += v * h + 0.5 * a * h * h;
      v += a * h;
    }
    // The midpoint rule misplaces each switch by at most h/2: error ≤ |Δa|·h per switch.
    EXPECT_NEAR(p_pred[axis], p, 1e-5) << "axis " << axis;
    EXPECT_NEAR(v_pred[axis], v, 1e-4) << "axis " << axis;
  }
  // Not a constant-velocity prediction: the commands moved it by centimetres.
  EXPECT_GT((p_pred - (p0 + v0.cwiseProduct(Eigen::Vector3d(delay_xy, delay_xy, delay_z))))
                .cwiseAbs()
                .maxCoeff(),
            0.01);
}

TEST(CommandHistory, EmptyHistoryPredictsConstantVelocity) {
  CommandHistory history;
  Eigen::Vector3d p, v;
  history.predict(1.0, 0.1, 0.05, Eigen::Vector3d(1, 2, 3), Eigen::Vector3d(1, -1, 2), &p, &v);
  EXPECT_TRUE(p.isApprox(Eigen::Vector3d(1.1, 1.9, 3.1)));
  EXPECT_TRUE(v.isApprox(Eigen::Vector3d(1, -1, 2)));
}

TEST(CommandHistory, OneStepAfterACommandItHasActedForThatLongOnly) {
  // A step of 2 m/s² sent at t = 0; at t = 0.01 with D = 0.1 it acts for the last 0.01 s of
  // the window: Δv = 0.02 m/s, Δp = ½·2·0.01² = 1e-4 m.
  CommandHistory history;
  history.push(0.0, Eigen::Vector3d(2.0, 0.0, 0.0));
  Eigen::Vector3d p, v;
  history.predict(0.01, 0.1, 0.1, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), &p, &v);
  EXPECT_NEAR(v.x(), 0.02, 1e-15);
  EXPECT_NEAR(p.x(), 1e-4, 1e-15);
}

TEST(CommandHistory, ActingCommandIsTheOneSentDelayAgo) {
  CommandHistory history;
  history.push(0.00, Eigen::Vector3d(1, 1, 1));
  history.push(0.10, Eigen::Vector3d(2, 2, 2));
  history.push(0.20, Eigen::Vector3d(3, 3, 3));
  const Eigen::Vector3d a = history.actingAt(0.25, 0.12, 0.02);
  EXPECT_EQ(a.x(), 2.0);                                 // sent by 0.13: the one of 0.10
  EXPECT_EQ(a.z(), 3.0);                                 // sent by 0.23: the one of 0.20
  EXPECT_EQ(history.actingAt(0.05, 0.1, 0.1).x(), 0.0);  // nothing has arrived yet
}

TEST(CommandHistory, ACommandAtTheSameTimeReplacesTheNewest) {
  CommandHistory history;
  history.push(0.0, Eigen::Vector3d(1, 0, 0));
  history.push(0.0, Eigen::Vector3d(5, 0, 0));
  EXPECT_EQ(history.size(), 1);
  EXPECT_EQ(history.actingAt(1.0, 0.1, 0.1).x(), 5.0);
}

TEST(CommandHistory, AFullRingHoldsItsOldestCommandBeforeIt) {
  // More commands than the ring keeps, all 1 m/s², 1 ms apart: the window of 0.6 s reaches
  // before the oldest kept one, which then counts as held since the window began.
  CommandHistory history;
  for (int k = 0; k < CommandHistory::kCapacity + 100; ++k) {
    history.push(0.001 * k, Eigen::Vector3d(1.0, 1.0, 1.0));
  }
  EXPECT_EQ(history.size(), CommandHistory::kCapacity);
  const double t = 0.001 * (CommandHistory::kCapacity + 100);
  Eigen::Vector3d p, v;
  history.predict(t, 0.6, 0.6, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), &p, &v);
  EXPECT_NEAR(v.x(), 0.6, 1e-12);
  EXPECT_NEAR(p.x(), 0.5 * 0.36, 1e-12);
}

TEST(CommandHistory, ReArmingAfterAFlightLongerThanTheRingStartsFromNothing) {
  // A flight of 20 s at 100 Hz (far more steps than the ring keeps), then reset() on arming and
  // one command of 2 m/s² at t = 30 s. 0.01 s later, with D = 0.1 s, it has acted for 0.01 s
  // only; before it, the vehicle produced nothing (it rested, or hovered).
  CommandHistory history;
  for (int k = 0; k < 2000; ++k) history.push(0.01 * k, Eigen::Vector3d(-3.0, -3.0, -3.0));
  history.reset();
  history.push(30.0, Eigen::Vector3d(2.0, 2.0, 2.0));
  Eigen::Vector3d p, v;
  history.predict(30.01, 0.1, 0.1, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), &p, &v);
  EXPECT_NEAR(v.x(), 0.02, 1e-12);
  EXPECT_NEAR(p.z(), 1e-4, 1e-12);
  EXPECT_EQ(history.actingAt(30.05, 0.1, 0.1), Eigen::Vector3d::Zero());
  EXPECT_EQ(history.actingAt(30.2, 0.1, 0.1), Eigen::Vector3d(2.0, 2.0, 2.0));
}

}  // namespace
}  // namespace cbf_teleop
