// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
// landingCommand(): the failsafe landing's velocity law on the state, with the learned
// disturbance, through the exact thrust direction.
#include "cbf_teleop/core/landing.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "cbf_teleop/core/attitude_map.h"
#include "cbf_teleop/core/thrust_map.h"

namespace cbf_teleop {
namespace {

constexpr double kDeg = M_PI / 180.0;
constexpr double kMass_kg = 0.033;

LandingParams params() {
  LandingParams p;
  p.start_speed_mps = 0.3;
  p.speed_ramp_mps2 = 0.0;
  p.max_speed_mps = 0.3;
  p.velocity_gain_per_s = 4.0;
  p.max_tilt_rad = 20.0 * kDeg;
  p.max_vertical_accel_mps2 = 3.0;
  return p;
}

/// The world-frame acceleration [m/s²] a command produces on a vehicle of kMass_kg whose thrust
/// is `scale` times the map's, with a horizontal bias b (trim, wind): eq. (3), written out.
Eigen::Vector3d produced(const CrazyflieCommand& c, double yaw_rad, double scale = 1.0,
                         const Eigen::Vector2d& b = Eigen::Vector2d::Zero()) {
  const double thrust_n = scale * pwmToThrust(crazyflie2ThrustMap(), c.thrust_pwm);
  Eigen::Vector3d a = rotationZxy(c.roll_rad, c.pitch_rad, yaw_rad).col(2) * thrust_n / kMass_kg -
                      Eigen::Vector3d(0.0, 0.0, kGravity_mps2);
  a.head<2>() += b;
  return a;
}

/// What the observer learns of such a vehicle hovering: d̂ = ((s − 1)·g/s) e₃ + b.
Eigen::Vector3d learned(double scale, const Eigen::Vector2d& b) {
  return Eigen::Vector3d(b.x(), b.y(), (scale - 1.0) * kGravity_mps2 / scale);
}

CrazyflieCommand land(const VehicleState& state, const Eigen::Vector3d& d) {
  return landingCommand(params(), LearnedVehicle::fromDisturbance(kMass_kg, d),
                        crazyflie2ThrustMap(), state, 0.0);
}

VehicleState at(const Eigen::Vector3d& velocity_mps, double yaw_rad = 0.0) {
  VehicleState s;
  s.position_m = Eigen::Vector3d(0.3, -0.2, 0.9);
  s.velocity_mps = velocity_mps;
  s.yaw_rad = yaw_rad;
  return s;
}

// PWM resolution of the thrust map near hover: 1 PWM ≈ 2.7e-6 N, on 0.033 kg ≈ 1e-4 m/s².
constexpr double kPwmAccuracy_mps2 = 1e-3;

TEST(Landing, AtRestItLevelsAndStartsTheDescent) {
  const CrazyflieCommand c = land(at(Eigen::Vector3d::Zero()), Eigen::Vector3d::Zero());
  EXPECT_EQ(c.roll_rad, 0.0);
  EXPECT_EQ(c.pitch_rad, 0.0);
  EXPECT_EQ(c.yaw_rate_radps, 0.0);
  // a_z = k·(−0.3 − 0) = −1.2 m/s².
  EXPECT_NEAR(produced(c, 0.0).z(), -1.2, kPwmAccuracy_mps2);
}

TEST(Landing, ItFliesTheVehicleTheObserverLearned) {
  // GIVEN a vehicle whose thrust is 15 % weaker or stronger than the map says, or with a trim
  // or wind, hovering long enough for the observer to learn d̂, WHEN it sinks at the descent
  // speed at rest horizontally, THEN the command makes it produce no acceleration at all (the
  // hover thrust and tilt it needs); and when it starts the descent from rest, the −1.2 m/s² the
  // law asks for, not 15 % more or less.
  for (double scale : {1.0, 0.85, 1.15}) {
    for (const Eigen::Vector2d& b : {Eigen::Vector2d(0.0, 0.0), Eigen::Vector2d(0.34, -0.2)}) {
      for (double yaw : {0.0, 1.0, -2.5}) {
        const CrazyflieCommand sinking =
            land(at(Eigen::Vector3d(0.0, 0.0, -0.3), yaw), learned(scale, b));
        EXPECT_LT(produced(sinking, yaw, scale, b).norm(), kPwmAccuracy_mps2)
            << scale << " " << b.transpose() << " " << yaw;
        EXPECT_EQ(sinking.yaw_rate_radps, 0.0);
        const CrazyflieCommand starting = land(at(Eigen::Vector3d::Zero(), yaw), learned(scale, b));
        EXPECT_LT((produced(starting, yaw, scale, b) - Eigen::Vector3d(0.0, 0.0, -1.2)).norm(),
                  kPwmAccuracy_mps2)
            << scale << " " << b.transpose() << " " << yaw;
      }
    }
  }
  // With no disturbance that is the nominal hover: level at m·g.
  const CrazyflieCommand hover = land(at(Eigen::Vector3d(0.0, 0.0, -0.3)), Eigen::Vector3d::Zero());
  EXPECT_NEAR(hover.thrust_pwm, thrustToPwm(crazyflie2ThrustMap(), kMass_kg * kGravity_mps2), 1e-6);
}

TEST(Landing, BrakesAtTheTiltLimitThenProportionally) {
  // 2 m/s along a heading: the law asks for 8 m/s², more than the 20° tilt gives with the
  // vertical thrust of a_z = −1.2 m/s², (g − 1.2)·tan 20° = 3.13: it brakes at that against the
  // motion. At 0.5 m/s it asks for 2 m/s², which it gets.
  for (double yaw : {0.0, 0.7}) {
    const Eigen::Vector3d dir(std::cos(0.3), std::sin(0.3), 0.0);
    const CrazyflieCommand fast = land(at(2.0 * dir, yaw), Eigen::Vector3d::Zero());
    const Eigen::Vector3d a = produced(fast, yaw);
    const double braking = (kGravity_mps2 - 1.2) * std::tan(20.0 * kDeg);
    EXPECT_LT((a.head<2>() + braking * dir.head<2>()).norm(), 0.01);
    EXPECT_NEAR(a.z(), -1.2, 0.01);
    const CrazyflieCommand slow = land(at(0.5 * dir, yaw), Eigen::Vector3d::Zero());
    const Eigen::Vector3d b = produced(slow, yaw);
    EXPECT_LT((b.head<2>() + 2.0 * dir.head<2>()).norm(), 0.01);
  }
}

TEST(Landing, ClimbingItBrakesDownwardsWithinTheVerticalLimit) {
  const CrazyflieCommand c = land(at(Eigen::Vector3d(0.0, 0.0, 1.5)), Eigen::Vector3d::Zero());
  EXPECT_NEAR(produced(c, 0.0).z(), -3.0, kPwmAccuracy_mps2);
}

TEST(Landing, TiltIsClampedAndTheVerticalAccelerationKept) {
  // A learned horizontal bias of 5 m/s² would need 27° against it: 20°, with the thrust that
  // keeps the vertical acceleration the law's.
  const Eigen::Vector2d b(5.0, 0.0);
  const CrazyflieCommand c = land(at(Eigen::Vector3d(0.0, 0.0, -0.3)), learned(1.0, b));
  EXPECT_NEAR(c.roll_rad, 0.0, 1e-12);
  EXPECT_NEAR(c.pitch_rad, -20.0 * kDeg, 1e-9);
  EXPECT_NEAR(produced(c, 0.0, 1.0, b).z(), 0.0, kPwmAccuracy_mps2);
}

TEST(Landing, TheDescentSpeedRampsUpToItsMaximum) {
  LandingParams p = params();
  p.start_speed_mps = 0.2;
  p.speed_ramp_mps2 = 0.05;
  p.max_speed_mps = 0.4;
  EXPECT_EQ(p.descentSpeedMps(-1.0), 0.2);
  EXPECT_EQ(p.descentSpeedMps(0.0), 0.2);
  EXPECT_NEAR(p.descentSpeedMps(2.0), 0.3, 1e-12);
  EXPECT_EQ(p.descentSpeedMps(4.0), 0.4);
  EXPECT_EQ(p.descentSpeedMps(100.0), 0.4);
  // Two seconds in, a vehicle sinking at 0.3 m/s is where the law wants it: no acceleration.
  const CrazyflieCommand c =
      landingCommand(p, LearnedVehicle::fromDisturbance(kMass_kg, Eigen::Vector3d::Zero()),
                     crazyflie2ThrustMap(), at(Eigen::Vector3d(0.0, 0.0, -0.3)), 2.0);
  EXPECT_LT(produced(c, 0.0).norm(), kPwmAccuracy_mps2);
}

TEST(Landing, ANonFiniteDisturbanceIsTheConfiguredVehicleAndEveryOutputIsFinite) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const CrazyflieCommand a = land(at(Eigen::Vector3d(0.0, 0.0, -0.3)), Eigen::Vector3d(nan, 0, 1));
  const CrazyflieCommand b = land(at(Eigen::Vector3d(0.0, 0.0, -0.3)), Eigen::Vector3d::Zero());
  EXPECT_EQ(a.thrust_pwm, b.thrust_pwm);
  EXPECT_EQ(a.pitch_rad, b.pitch_rad);
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> any(-1e3, 1e3);
  for (int i = 0; i < 10000; ++i) {
    const CrazyflieCommand c = land(at(Eigen::Vector3d(any(rng), any(rng), any(rng)), any(rng)),
                                    Eigen::Vector3d(any(rng), any(rng), any(rng)));
    ASSERT_TRUE(std::isfinite(c.roll_rad) && std::isfinite(c.pitch_rad) &&
                std::isfinite(c.thrust_pwm));
    ASSERT_LE(std::fabs(c.roll_rad), 20.0 * kDeg + 1e-12);
    ASSERT_LE(std::fabs(c.pitch_rad), 20.0 * kDeg + 1e-12);
    ASSERT_GE(c.thrust_pwm, 0.0);
    ASSERT_LE(c.thrust_pwm, 60000.0);
  }
}

}  // namespace
}  // namespace cbf_teleop
