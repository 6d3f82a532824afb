// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
// LearnedVehicle: the observer's bias read as a thrust scale and a horizontal bias.
#include "cbf_teleop/core/learned_vehicle.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

namespace cbf_teleop {
namespace {

constexpr double kMass_kg = 0.033;

TEST(LearnedVehicle, FromDisturbance) {
  const LearnedVehicle nominal = LearnedVehicle::fromDisturbance(kMass_kg, Eigen::Vector3d::Zero());
  EXPECT_EQ(nominal.thrust_scale, 1.0);
  EXPECT_EQ(nominal.horizontal_bias_mps2, Eigen::Vector2d::Zero());
  // A vehicle 15 % strong hovers at 1/1.15 of the configured hover thrust, and the observer
  // sees (1.15 − 1)·g/1.15 upwards: the scale comes back.
  const double d_z = 0.15 * kGravity_mps2 / 1.15;
  const LearnedVehicle strong =
      LearnedVehicle::fromDisturbance(kMass_kg, Eigen::Vector3d(0.3, -0.1, d_z));
  EXPECT_NEAR(strong.thrust_scale, 1.15, 1e-12);
  EXPECT_EQ(strong.horizontal_bias_mps2, Eigen::Vector2d(0.3, -0.1));
  EXPECT_EQ(strong.mass_kg, kMass_kg);
  for (const Eigen::Vector3d& bad :
       {Eigen::Vector3d(std::numeric_limits<double>::quiet_NaN(), 0.0, 0.0),
        Eigen::Vector3d(0.0, 0.0, 0.5 * kGravity_mps2), Eigen::Vector3d(0.0, 0.0, -6.0)}) {
    const LearnedVehicle v = LearnedVehicle::fromDisturbance(kMass_kg, bad);
    EXPECT_EQ(v.thrust_scale, 1.0) << bad.transpose();
    EXPECT_EQ(v.horizontal_bias_mps2, Eigen::Vector2d::Zero()) << bad.transpose();
  }
}

TEST(LearnedVehicle, CommandIsTheInverseOfAcceleration) {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int i = 0; i < 2000; ++i) {
    const LearnedVehicle v = LearnedVehicle::fromDisturbance(
        kMass_kg, Eigen::Vector3d(0.5 * u(rng), 0.5 * u(rng), 2.0 * u(rng)));
    const Eigen::Vector3d a(4.0 * u(rng), 4.0 * u(rng), 3.0 * u(rng));
    const double yaw = 3.0 * u(rng);
    const AttitudeThrust c = v.command(a, yaw);
    ASSERT_LT((v.acceleration(c, yaw) - a).norm(), 1e-9) << i;
  }
  // Hover of the configured vehicle: level at m·g.
  const LearnedVehicle nominal = LearnedVehicle::fromDisturbance(kMass_kg, Eigen::Vector3d::Zero());
  const AttitudeThrust hover = nominal.command(Eigen::Vector3d::Zero(), 0.4);
  EXPECT_NEAR(hover.roll_rad, 0.0, 1e-12);
  EXPECT_NEAR(hover.pitch_rad, 0.0, 1e-12);
  EXPECT_NEAR(hover.thrust_n, kMass_kg * kGravity_mps2, 1e-12);
  // A command no up-pointing thrust gives: level, zero thrust, never NaN.
  const AttitudeThrust fall = nominal.command(Eigen::Vector3d(0.0, 0.0, -20.0), 0.0);
  EXPECT_EQ(fall.thrust_n, 0.0);
}

TEST(LearnedVehicle, AScaledVehicleScalesEveryThrust) {
  // The same command: a vehicle 15 % strong accelerates at 1.15 times the specific thrust.
  const LearnedVehicle strong = LearnedVehicle::fromDisturbance(
      kMass_kg, Eigen::Vector3d(0.0, 0.0, 0.15 * kGravity_mps2 / 1.15));
  const AttitudeThrust c{0.2, -0.1, 0.3};
  const Eigen::Vector3d t = rotationZxy(0.2, -0.1, 0.7).col(2) * 0.3 / kMass_kg;
  EXPECT_LT(
      (strong.acceleration(c, 0.7) - (1.15 * t - Eigen::Vector3d(0.0, 0.0, kGravity_mps2))).norm(),
      1e-9);
}

TEST(VehicleLearning, DisturbanceItselfOnTheGroundAndJustAfterLiftOff) {
  VehicleLearning learning(4.0, 0.08);
  EXPECT_EQ(learning.disturbance(), Eigen::Vector3d::Zero());
  double t = 0.0;
  // On the ground the observer saturates (the vehicle does not move): taken as it is, and
  // forgotten as fast as the observer forgets it.
  for (; t < 2.0; t += 0.01) learning.add(t, 0.0, Eigen::Vector3d(0.0, 0.0, 2.0));
  EXPECT_EQ(learning.disturbance(), Eigen::Vector3d(0.0, 0.0, 2.0));
  for (; t < 5.0; t += 0.01) learning.add(t, 0.5, Eigen::Vector3d(0.1, 0.0, 1.3));
  EXPECT_EQ(learning.disturbance(), Eigen::Vector3d(0.1, 0.0, 1.3));
  // A non-finite d̂ is ignored.
  learning.add(t, 0.5, Eigen::Vector3d(std::numeric_limits<double>::quiet_NaN(), 0.0, 0.0));
  EXPECT_EQ(learning.disturbance(), Eigen::Vector3d(0.1, 0.0, 1.3));
  learning.reset();
  EXPECT_EQ(learning.disturbance(), Eigen::Vector3d::Zero());
}

TEST(VehicleLearning, AveragesASteadyBiasOverItsTimeConstant) {
  // Airborne for longer than the time constant: a step in d̂ is followed slowly (its average
  // moves as 1 − e^{−t/T}, the step's spread shrinks it a little more for a while) and then
  // fully; zero-mean noise on a steady bias averages out.
  VehicleLearning learning(4.0, 0.08);
  double t = 0.0;
  for (; t < 4.5; t += 0.01) learning.add(t, 0.8, Eigen::Vector3d(0.0, 0.0, 1.0));
  EXPECT_EQ(learning.disturbance().z(), 1.0);
  const double t_step = t;
  for (; t < t_step + 4.0; t += 0.01) learning.add(t, 0.8, Eigen::Vector3d(0.0, 0.0, 2.0));
  EXPECT_GT(learning.disturbance().z(), 1.3);
  EXPECT_LT(learning.disturbance().z(), 2.0 - std::exp(-1.0) + 0.01);
  for (; t < t_step + 40.0; t += 0.01) learning.add(t, 0.8, Eigen::Vector3d(0.0, 0.0, 2.0));
  EXPECT_NEAR(learning.disturbance().z(), 2.0, 0.01);
  std::mt19937_64 rng(9);
  std::normal_distribution<double> noise(0.0, 0.024);
  VehicleLearning steady(4.0, 0.08);
  double worst = 0.0;
  for (double s = 0.0; s < 60.0; s += 0.01) {
    steady.add(s, 0.8, Eigen::Vector3d(0.34, noise(rng), 1.28 + noise(rng)));
    if (s > 20.0) worst = std::max(worst, std::fabs(steady.disturbance().z() - 1.28));
  }
  EXPECT_LT(worst, 0.01);
  EXPECT_NEAR(steady.disturbance().x(), 0.34, 1e-9);  // no spread, no shrink
  EXPECT_LT(std::fabs(steady.disturbance().y()), 0.01);
}

TEST(VehicleLearning, ABiasThatSwingsWithThePilotIsMostlyNotFlown) {
  // d̂ swinging by ±0.3 m/s² (the observer under stick slams) about a small mean of 0.05: the
  // learned bias is shrunk to a fraction of that mean; a 0.34 m/s² trim under the same swings is
  // mostly kept.
  VehicleLearning swinging(4.0, 0.08), trimmed(4.0, 0.08);
  for (double t = 0.0; t < 60.0; t += 0.01) {
    const double swing = 0.3 * std::sin(2.0 * M_PI * 0.7 * t);
    swinging.add(t, 0.8, Eigen::Vector3d(0.05 + swing, 0.0, 0.0));
    trimmed.add(t, 0.8, Eigen::Vector3d(0.34 + swing, 0.0, 0.0));
  }
  EXPECT_LT(std::fabs(swinging.disturbance().x()), 0.02);
  EXPECT_GT(trimmed.disturbance().x(), 0.2);
  EXPECT_LT(trimmed.disturbance().x(), 0.36);
}

}  // namespace
}  // namespace cbf_teleop
