// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
#include "cbf_teleop/core/yaw_hold.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <string>
#include <vector>

namespace cbf_teleop {
namespace {

constexpr double kDeg = M_PI / 180.0;
constexpr double kDt = 0.01;

YawHoldParams params() {
  YawHoldParams p;
  p.kp_per_s = 3.0;
  p.ki_per_s2 = 0.5;
  p.kd = 0.05;
  p.max_yaw_rate_radps = 90.0 * kDeg;
  p.max_integral_radps = 20.0 * kDeg;
  p.stick_threshold_radps = 5.0 * kDeg;
  p.max_dt_s = 0.1;
  p.setpoint_rad = 0.0;
  return p;
}

// Yaw-rate integrator: ψ(t+dt) = wrap(ψ + dt·(u + disturbance)).
struct Plant {
  double yaw_rad;
  double disturbance_radps = 0.0;
  void step(double u) { yaw_rad = wrapToPi(yaw_rad + kDt * (u + disturbance_radps)); }
};

TEST(WrapToPi, HalfOpenInterval) {
  EXPECT_DOUBLE_EQ(wrapToPi(M_PI), M_PI);
  EXPECT_DOUBLE_EQ(wrapToPi(-M_PI), M_PI);
  EXPECT_DOUBLE_EQ(wrapToPi(3.0 * M_PI), M_PI);
  EXPECT_NEAR(wrapToPi(-1.5 * M_PI), 0.5 * M_PI, 1e-15);
  EXPECT_NEAR(wrapToPi(2.0 * M_PI + 0.1), 0.1, 1e-15);
  EXPECT_EQ(wrapToPi(0.25), 0.25);
  EXPECT_TRUE(std::isnan(wrapToPi(std::numeric_limits<double>::quiet_NaN())));
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> angle(-1000.0, 1000.0);
  for (int i = 0; i < 10000; ++i) {
    const double a = angle(rng);
    const double w = wrapToPi(a);
    EXPECT_GT(w, -M_PI);
    EXPECT_LE(w, M_PI);
    EXPECT_NEAR(std::remainder(a - w, 2.0 * M_PI), 0.0, 1e-9);
  }
}

TEST(YawHoldParams, ZeroStructFailsValidStructPasses) {
  EXPECT_TRUE(params().validate().empty());
  const std::vector<std::string> errors = YawHoldParams{}.validate();
  for (const char* key : {"kp_per_s", "max_yaw_rate_dps", "stick_threshold_dps", "max_dt_s"}) {
    EXPECT_TRUE(std::any_of(errors.begin(), errors.end(), [&](const std::string& e) {
      return e.rfind(std::string(key) + ": ", 0) == 0;
    })) << key;
  }
  YawHoldParams p = params();
  p.max_integral_radps = 2.0 * p.max_yaw_rate_radps;
  ASSERT_EQ(p.validate().size(), 1u);
  EXPECT_EQ(p.validate()[0].rfind("max_integral_dps: must be in [0, ", 0), 0u) << p.validate()[0];
  EXPECT_NE(p.validate()[0].find(" deg/s] (at most max_yaw_rate_dps)"), std::string::npos)
      << p.validate()[0];
  p = params();
  p.ki_per_s2 = -1.0;
  ASSERT_EQ(p.validate().size(), 1u);
  EXPECT_EQ(p.validate()[0], "ki_per_s2: must be at least 0");
  p = params();
  p.setpoint_rad = std::nan("");
  ASSERT_EQ(p.validate().size(), 1u);
  EXPECT_EQ(p.validate()[0], "setpoint_deg: must be a finite number");
}

// From ±170° to each setpoint the PID takes the short way (through ±180° where that is shorter),
// never exceeds its saturation and settles within 0.5°.
TEST(YawHold, ConvergesFromPlusMinus170TheShortWay) {
  for (double setpoint_deg : {0.0, 180.0, 90.0, -135.0}) {
    for (double start_deg : {170.0, -170.0}) {
      YawHoldParams p = params();
      p.setpoint_rad = setpoint_deg * kDeg;
      YawHold hold(p);
      Plant plant{start_deg * kDeg};
      const double initial_error = wrapToPi(p.setpoint_rad - plant.yaw_rad);
      double travelled = 0.0;
      double t = 0.0;
      for (int i = 0; i < 2000; ++i, t += kDt) {
        const double u = hold.update(t, plant.yaw_rad, 0.0);
        ASSERT_TRUE(std::isfinite(u));
        ASSERT_LE(std::fabs(u), p.max_yaw_rate_radps + 1e-12);
        if (i == 1) {
          EXPECT_GT(u * initial_error, 0.0)
              << "turned the long way " << start_deg << " -> " << setpoint_deg;
        }
        EXPECT_TRUE(hold.holding());
        travelled += kDt * u;
        plant.step(u);
      }
      EXPECT_NEAR(wrapToPi(plant.yaw_rad - p.setpoint_rad), 0.0, 0.5 * kDeg)
          << start_deg << " -> " << setpoint_deg;
      // Short way: the signed rotation equals the wrapped initial error, not error ∓ 2π.
      EXPECT_NEAR(travelled, initial_error, 2.0 * kDeg);
    }
  }
}

TEST(YawHold, IntegralRemovesConstantDisturbance) {
  YawHold hold(params());
  Plant plant{0.3};
  plant.disturbance_radps = 5.0 * kDeg;
  double t = 0.0;
  for (int i = 0; i < 4000; ++i, t += kDt) plant.step(hold.update(t, plant.yaw_rad, 0.0));
  EXPECT_NEAR(plant.yaw_rad, 0.0, 0.05 * kDeg);
}

TEST(YawHold, StickPassesThroughAndMovesTheSetpoint) {
  YawHold hold(params());
  Plant plant{0.0};
  double t = 0.0;
  for (int i = 0; i < 100; ++i, t += kDt) plant.step(hold.update(t, plant.yaw_rad, 0.0));
  const double stick = 60.0 * kDeg;
  for (int i = 0; i < 150; ++i, t += kDt) {
    const double u = hold.update(t, plant.yaw_rad, stick);
    EXPECT_EQ(u, stick);  // bit for bit
    EXPECT_FALSE(hold.holding());
    EXPECT_EQ(hold.setpointRad(), plant.yaw_rad);
    plant.step(u);
  }
  const double released_at = hold.setpointRad();
  EXPECT_NEAR(released_at, 89.4 * kDeg, 0.1 * kDeg);
  for (int i = 0; i < 1000; ++i, t += kDt) plant.step(hold.update(t, plant.yaw_rad, 0.0));
  EXPECT_EQ(hold.setpointRad(), released_at);
  EXPECT_NEAR(plant.yaw_rad, released_at, 0.2 * kDeg);  // the new heading, not 0
  // Below the threshold counts as centred.
  EXPECT_NE(hold.update(t, plant.yaw_rad + 0.5, 4.0 * kDeg), 4.0 * kDeg);
  EXPECT_TRUE(hold.holding());
  // reset() returns to the configured setpoint.
  hold.reset();
  EXPECT_EQ(hold.setpointRad(), 0.0);
  hold.reset(3.0 * M_PI);
  EXPECT_DOUBLE_EQ(hold.setpointRad(), M_PI);
}

// The vehicle is held at 90° from the setpoint for 20 s (e.g. a yaw-locked test stand) and then
// released: with anti-windup the overshoot stays small.
TEST(YawHold, AntiWindupLimitsOvershootAfterLongSaturation) {
  const YawHoldParams p = params();
  YawHold hold(p);
  double t = 0.0;
  for (int i = 0; i < 2000; ++i, t += kDt) {
    const double u = hold.update(t, 90.0 * kDeg, 0.0);
    EXPECT_NEAR(u, -p.max_yaw_rate_radps, 1e-12);
  }
  Plant plant{90.0 * kDeg};
  double most_negative = 0.0;
  for (int i = 0; i < 3000; ++i, t += kDt) {
    plant.step(hold.update(t, plant.yaw_rad, 0.0));
    most_negative = std::min(most_negative, plant.yaw_rad);
  }
  EXPECT_GT(most_negative, -3.0 * kDeg);
  EXPECT_NEAR(plant.yaw_rad, 0.0, 0.1 * kDeg);
}

TEST(YawHold, NonFiniteInputsAndTimeGaps) {
  const YawHoldParams p = params();
  YawHold hold(p);
  EXPECT_EQ(hold.update(0.0, std::numeric_limits<double>::quiet_NaN(), 0.0), 0.0);
  EXPECT_EQ(hold.update(0.0, std::numeric_limits<double>::quiet_NaN(), 30.0 * kDeg), 30.0 * kDeg);
  // NaN stick counts as centred: PID output, finite.
  const double u = hold.update(0.0, 0.2, std::numeric_limits<double>::quiet_NaN());
  EXPECT_TRUE(std::isfinite(u));
  EXPECT_NEAR(u, -p.kp_per_s * 0.2, 1e-12);  // first step: no D, no I
  // After a gap longer than max_dt_s: no derivative kick from the yaw change over the gap.
  EXPECT_NEAR(hold.update(5.0, 0.4, 0.0), -p.kp_per_s * 0.4, 1e-12);
  // Normal step: derivative of the measurement acts.
  const double with_d = hold.update(5.01, 0.41, 0.0);
  const double expected_p_d = -p.kp_per_s * 0.41 - p.kd * (0.01 / 0.01);
  EXPECT_NEAR(with_d, expected_p_d + p.ki_per_s2 * (-0.41 * 0.01), 1e-9);
  // The derivative uses the wrapped difference across ±π.
  YawHold h2(p);
  h2.reset(M_PI);
  h2.update(0.0, M_PI - 0.01, 0.0);
  const double across = h2.update(0.01, -M_PI + 0.01, 0.0);  // moved +0.02 rad in 0.01 s
  EXPECT_NEAR(across,
              std::clamp(-p.kp_per_s * 0.01 - p.kd * 2.0 + p.ki_per_s2 * (-0.01 * 0.01),
                         -p.max_yaw_rate_radps, p.max_yaw_rate_radps),
              1e-9);
}

}  // namespace
}  // namespace cbf_teleop
