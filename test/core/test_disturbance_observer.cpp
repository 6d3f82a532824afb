// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
// GIVEN a vehicle whose acceleration differs from the model's by a constant error, a thrust
// scale, a trim fixed in its body frame or a wind fixed in the world,
// WHEN DisturbanceObserver / VehicleObserver are fed the velocity it reaches step by step,
// THEN they learn that error (and tell a trim from a wind once the heading turns), stay within
// their clamps, learn nothing across a restart and nothing from a step back in time.
#include "cbf_teleop/core/disturbance_observer.h"

#include <gtest/gtest.h>

#include <cmath>

#include "cbf_teleop/core/attitude_map.h"

namespace cbf_teleop {
namespace {

constexpr double kDt = 0.01;

DisturbanceObserverParams biasParams(double time_constant_s, double max_mps2) {
  DisturbanceObserverParams p;
  p.time_constant_s = time_constant_s;
  p.max_mps2 = max_mps2;
  return p;
}

VehicleObserverParams vehicleParams(double bias_time_constant_s) {
  VehicleObserverParams p;
  p.bias = biasParams(bias_time_constant_s, 2.0);
  p.thrust_scale_time_constant_s = 0.5;
  p.thrust_scale_range = 0.4;
  return p;
}

Eigen::Vector2d rotate(double yaw_rad, const Eigen::Vector2d& v) {
  const double c = std::cos(yaw_rad), s = std::sin(yaw_rad);
  return Eigen::Vector2d(c * v.x() - s * v.y(), s * v.x() + c * v.y());
}

TEST(DisturbanceObserver, LearnsAConstantErrorWithItsTimeConstant) {
  DisturbanceObserver observer(biasParams(1.0, 2.0));
  const Eigen::Vector3d modelled(0.5, -1.0, 0.2);
  const Eigen::Vector3d error(0.3, -0.2, 0.1);
  Eigen::Vector3d v = Eigen::Vector3d::Zero();
  for (int k = 0; k <= 100; ++k) {  // 1 s: one time constant
    observer.update(k * kDt, v, modelled);
    v += (modelled + error) * kDt;
  }
  // After one time constant about 1 − 1/e of the error is learned.
  EXPECT_NEAR(observer.bias().x() / error.x(), 1.0 - std::exp(-1.0), 0.01);
  for (int k = 101; k <= 1000; ++k) {
    observer.update(k * kDt, v, modelled);
    v += (modelled + error) * kDt;
  }
  EXPECT_NEAR((observer.bias() - error).norm(), 0.0, 1e-3);
}

TEST(DisturbanceObserver, ClampsEachAxisAndIsOffWithAZeroTimeConstant) {
  DisturbanceObserver clamped(biasParams(0.1, 0.5));
  DisturbanceObserver off(biasParams(0.0, 0.5));
  Eigen::Vector3d v = Eigen::Vector3d::Zero();
  const Eigen::Vector3d error(3.0, -3.0, 0.2);
  for (int k = 0; k <= 300; ++k) {
    clamped.update(k * kDt, v, Eigen::Vector3d::Zero());
    off.update(k * kDt, v, Eigen::Vector3d::Zero());
    v += error * kDt;
  }
  EXPECT_DOUBLE_EQ(clamped.bias().x(), 0.5);
  EXPECT_DOUBLE_EQ(clamped.bias().y(), -0.5);
  EXPECT_NEAR(clamped.bias().z(), 0.2, 1e-6);
  EXPECT_EQ(off.bias(), Eigen::Vector3d::Zero());
}

TEST(DisturbanceObserver, NoVelocityChangeAcrossARestartOrABackwardStepIsLearned) {
  DisturbanceObserver observer(biasParams(0.05, 2.0));
  observer.update(0.0, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero());
  observer.update(kDt, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero());
  ASSERT_EQ(observer.bias(), Eigen::Vector3d::Zero());
  // A gap: the velocity jumps by 1 m/s while no pose came. After restart() the jump is stored,
  // not differentiated.
  observer.restart();
  observer.update(0.5, Eigen::Vector3d(1.0, 0.0, 0.0), Eigen::Vector3d::Zero());
  EXPECT_EQ(observer.bias(), Eigen::Vector3d::Zero());
  // A step back in time (or a repeated stamp) is ignored.
  observer.update(0.5, Eigen::Vector3d(5.0, 0.0, 0.0), Eigen::Vector3d::Zero());
  observer.update(0.4, Eigen::Vector3d(5.0, 0.0, 0.0), Eigen::Vector3d::Zero());
  EXPECT_EQ(observer.bias(), Eigen::Vector3d::Zero());
  // The next forward step is differentiated from the stored 1 m/s.
  observer.update(0.5 + kDt, Eigen::Vector3d(1.0, 0.0, 0.0), Eigen::Vector3d::Zero());
  EXPECT_EQ(observer.bias(), Eigen::Vector3d::Zero());
}

TEST(DisturbanceObserver, ValidateNamesEveryBadKey) {
  EXPECT_TRUE(biasParams(0.0, 2.0).validate("").empty());
  EXPECT_TRUE(biasParams(1.0, 2.0).validate("").empty());
  const std::vector<std::string> e = biasParams(0.01, -1.0).validate("rectifier.braking.");
  ASSERT_EQ(e.size(), 2u);
  EXPECT_EQ(e[0].rfind("rectifier.braking.disturbance_time_constant_s:", 0), 0u);
  EXPECT_EQ(e[1].rfind("rectifier.braking.max_disturbance_mps2:", 0), 0u);
  EXPECT_EQ(biasParams(std::nan(""), 2.0).validate("").size(), 1u);
}

/// A vehicle whose acceleration is scale·f + wind + R(ψ)·trim, flown through the observer for
/// duration_s with specific thrust f (world) and heading ψ = yaw_rate·t.
struct Vehicle {
  double scale = 1.0;
  Eigen::Vector2d wind = Eigen::Vector2d::Zero();
  Eigen::Vector2d trim = Eigen::Vector2d::Zero();  ///< In the yaw-aligned frame.
  Eigen::Vector3d f = Eigen::Vector3d(0.0, 0.0, kGravity_mps2);
  double yaw_rate_radps = 0.0;

  Eigen::Vector3d acceleration(double yaw_rad) const {
    Eigen::Vector3d a = scale * f - Eigen::Vector3d(0.0, 0.0, kGravity_mps2);
    a.head<2>() += wind + rotate(yaw_rad, trim);
    return a;
  }

  /// Flies from t0_s for duration_s; returns the end time.
  double fly(VehicleObserver* observer, double t0_s, double duration_s, Eigen::Vector3d* v) const {
    const int steps = static_cast<int>(std::lround(duration_s / kDt));
    for (int k = 0; k <= steps; ++k) {
      const double t = t0_s + k * kDt;
      const double yaw = yaw_rate_radps * t;
      observer->update(t, *v, yaw, f);
      *v += acceleration(yaw) * kDt;
    }
    return t0_s + steps * kDt;
  }
};

TEST(VehicleObserver, LearnsTheThrustScaleWhileFlyingAndClampsItToItsRange) {
  for (double scale : {0.86, 1.0, 1.15}) {
    SCOPED_TRACE(scale);
    VehicleObserver observer(vehicleParams(1.0));
    Vehicle vehicle;
    vehicle.scale = scale;
    Eigen::Vector3d v = Eigen::Vector3d::Zero();
    vehicle.fly(&observer, 0.0, 5.0, &v);  // ten time constants
    EXPECT_NEAR(observer.thrustScale(), scale, 1e-4);
    EXPECT_NEAR(observer.thrustScaleLearnedS(), 5.0, 2 * kDt);
    // A pure vertical error is no horizontal bias.
    EXPECT_NEAR(observer.bias(0.0).norm(), 0.0, 1e-9);
  }
  VehicleObserver observer(vehicleParams(1.0));
  Vehicle weak;
  weak.scale = 0.3;  // beyond 1 − 0.4
  Eigen::Vector3d v = Eigen::Vector3d::Zero();
  weak.fly(&observer, 0.0, 5.0, &v);
  EXPECT_DOUBLE_EQ(observer.thrustScale(), 0.6);
}

TEST(VehicleObserver, BelowHalfTheWeightInThrustTheScaleIsNotLearned) {
  // Idle motors on the ground or a free fall: (Δv_z/Δt + g)/f_z says nothing about the map.
  VehicleObserver observer(vehicleParams(1.0));
  Vehicle idle;
  idle.scale = 0.8;
  idle.f = Eigen::Vector3d(0.0, 0.0, 0.3 * kGravity_mps2);
  Eigen::Vector3d v = Eigen::Vector3d::Zero();
  idle.fly(&observer, 0.0, 2.0, &v);
  EXPECT_EQ(observer.thrustScale(), 1.0);
  EXPECT_EQ(observer.thrustScaleLearnedS(), 0.0);
}

TEST(VehicleObserver, ATurningHeadingTellsATrimFromAWind) {
  // A trim turns with the vehicle, a wind does not: with the heading turning, the bias each
  // learns predicts the error at every heading, including headings it was not learned at.
  const Eigen::Vector2d trim(0.25, -0.1), wind(-0.15, 0.2);
  for (int which = 0; which < 3; ++which) {
    SCOPED_TRACE(which);
    Vehicle vehicle;
    vehicle.trim = which != 1 ? trim : Eigen::Vector2d::Zero();
    vehicle.wind = which != 0 ? wind : Eigen::Vector2d::Zero();
    vehicle.f = Eigen::Vector3d(0.4, -0.3, kGravity_mps2);  // tilted: the scale multiplies it
    vehicle.scale = 1.1;
    vehicle.yaw_rate_radps = 1.0;
    VehicleObserver observer(vehicleParams(1.0));
    Eigen::Vector3d v = Eigen::Vector3d::Zero();
    vehicle.fly(&observer, 0.0, 60.0, &v);
    for (double yaw = -3.0; yaw <= 3.0; yaw += 0.5) {
      const Eigen::Vector2d truth = vehicle.wind + rotate(yaw, vehicle.trim);
      EXPECT_NEAR((observer.bias(yaw).head<2>() - truth).norm(), 0.0, 0.01) << "yaw " << yaw;
    }
  }
}

TEST(VehicleObserver, WithAFixedHeadingTheSumOfTrimAndWindIsLearned) {
  Vehicle vehicle;
  vehicle.trim = Eigen::Vector2d(0.2, 0.0);
  vehicle.wind = Eigen::Vector2d(0.0, -0.1);
  VehicleObserver observer(vehicleParams(1.0));
  Eigen::Vector3d v = Eigen::Vector3d::Zero();
  vehicle.fly(&observer, 0.0, 20.0, &v);
  EXPECT_NEAR((observer.bias(0.0).head<2>() - Eigen::Vector2d(0.2, -0.1)).norm(), 0.0, 1e-3);
}

TEST(VehicleObserver, ResetForgetsAndRestartSkipsTheGap) {
  VehicleObserver observer(vehicleParams(1.0));
  Vehicle vehicle;
  vehicle.scale = 0.9;
  vehicle.trim = Eigen::Vector2d(0.3, 0.0);
  Eigen::Vector3d v = Eigen::Vector3d::Zero();
  const double t = vehicle.fly(&observer, 0.0, 5.0, &v);
  const double scale = observer.thrustScale();
  const Eigen::Vector3d bias = observer.bias(0.0);
  ASSERT_LT(scale, 0.95);
  // A velocity jump over a gap, after restart(), changes nothing.
  observer.restart();
  observer.update(t + 0.5, v + Eigen::Vector3d(2.0, -2.0, 2.0), 0.0, vehicle.f);
  EXPECT_EQ(observer.thrustScale(), scale);
  EXPECT_EQ(observer.bias(0.0), bias);
  observer.reset();
  EXPECT_EQ(observer.thrustScale(), 1.0);
  EXPECT_EQ(observer.bias(0.7), Eigen::Vector3d::Zero());
  EXPECT_EQ(observer.thrustScaleLearnedS(), 0.0);
}

TEST(VehicleObserver, ValidateNamesEveryBadKey) {
  EXPECT_TRUE(vehicleParams(1.0).validate("").empty());
  VehicleObserverParams p = vehicleParams(1.0);
  p.thrust_scale_time_constant_s = 0.0;
  p.thrust_scale_range = 1.0;
  p.bias.max_mps2 = 9.0;
  const std::vector<std::string> e = p.validate("x.");
  ASSERT_EQ(e.size(), 3u);
  EXPECT_EQ(e[0].rfind("x.max_disturbance_mps2:", 0), 0u);
  EXPECT_EQ(e[1].rfind("x.thrust_scale_time_constant_s:", 0), 0u);
  EXPECT_EQ(e[2].rfind("x.thrust_scale_range:", 0), 0u);
}

}  // namespace
}  // namespace cbf_teleop
