// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
#include "cbf_teleop/core/attitude_map.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <vector>

namespace cbf_teleop {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kMass_kg = 0.033;
constexpr double kG = kGravity_mps2;

// Eq. (1) exactly as printed in the paper, typed in independently of the implementation.
Eigen::Matrix3d paperEq1(double phi, double theta, double psi) {
  const double sf = std::sin(phi), cf = std::cos(phi);
  const double st = std::sin(theta), ct = std::cos(theta);
  const double sp = std::sin(psi), cp = std::cos(psi);
  Eigen::Matrix3d r;
  r(0, 0) = cp * ct - sf * sp * st;
  r(0, 1) = -cf * sp;
  r(0, 2) = cp * st + ct * sf * sp;
  r(1, 0) = ct * sp + cp * sf * st;
  r(1, 1) = cf * cp;
  r(1, 2) = sp * st - cp * ct * sf;
  r(2, 0) = -cf * st;
  r(2, 1) = sf;
  r(2, 2) = cf * ct;
  return r;
}

Eigen::Matrix3d elementaryRotation(int axis, double angle) {
  return Eigen::Matrix3d(Eigen::AngleAxisd(angle, Eigen::Vector3d::Unit(axis)).toRotationMatrix());
}

AccelerationMap makeMap(AttitudeModel model, bool measured) {
  AccelerationMap map;
  map.model = model;
  map.mass_kg = kMass_kg;
  map.thrust_from_measured_tilt = measured;
  map.max_compensated_tilt_rad = 0.7;
  return map;
}

// Yaw angles for the round trips: a grid over (−π, π] with both ends, and large angles.
std::vector<double> yawAngles() {
  std::vector<double> yaws;
  for (int i = -12; i <= 12; ++i) yaws.push_back(i * kPi / 12.0);
  yaws.push_back(std::nextafter(kPi, 0.0));
  yaws.push_back(-std::nextafter(kPi, 0.0));
  for (double big : {2.0 * kPi, 7.5, -13.0, 100.0, -1000.25, 12345.678}) yaws.push_back(big);
  return yaws;
}

// |x − y| ≤ tol·max(1, |y|): relative for magnitudes above 1 (in the value's own unit), absolute
// below, so an angle of exactly 0 is not held to a relative standard it cannot meet.
::testing::AssertionResult near(double x, double y, double tol) {
  const double err = std::fabs(x - y);
  if (err <= tol * std::max(1.0, std::fabs(y))) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << x << " vs " << y << " (error " << err << ")";
}

::testing::AssertionResult nearRel(double x, double y, double tol) {
  const double err = std::fabs(x - y);
  if (err <= tol * std::fabs(y)) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure()
         << x << " vs " << y << " (relative error " << err / std::fabs(y) << ")";
}

/// Calls each(φ, θ, ψ) for `count` triples of angles drawn uniformly from [−π, π) with `seed`.
template <class Each>
void forRandomAngles(std::uint64_t seed, int count, Each each) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> angle(-kPi, kPi);
  for (int k = 0; k < count; ++k) {
    const double phi = angle(rng), theta = angle(rng), psi = angle(rng);
    each(phi, theta, psi);
  }
}

TEST(RotationZxy, EqualsPaperEquation1EntryByEntry) {
  forRandomAngles(101, 2000, [](double phi, double theta, double psi) {
    const Eigen::Matrix3d r = rotationZxy(phi, theta, psi);
    const Eigen::Matrix3d paper = paperEq1(phi, theta, psi);
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 3; ++j) {
        EXPECT_NEAR(r(i, j), paper(i, j), 1e-15) << "entry (" << i << "," << j << ")";
      }
    }
  });
}

TEST(RotationZxy, IsRzRxRyAndARotation) {
  forRandomAngles(102, 500, [](double phi, double theta, double psi) {
    const Eigen::Matrix3d r = rotationZxy(phi, theta, psi);
    const Eigen::Matrix3d product =
        elementaryRotation(2, psi) * elementaryRotation(0, phi) * elementaryRotation(1, theta);
    EXPECT_LT((r - product).cwiseAbs().maxCoeff(), 1e-15);
    EXPECT_LT((r.transpose() * r - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff(), 1e-15);
    EXPECT_NEAR(r.determinant(), 1.0, 1e-15);
  });
}

TEST(RotationZxy, BodyZAxisMatchesTheStatedColumn) {
  forRandomAngles(103, 200, [](double f, double t, double p) {
    const Eigen::Vector3d z = rotationZxy(f, t, p) * Eigen::Vector3d::UnitZ();
    EXPECT_NEAR(z.x(), std::cos(p) * std::sin(t) + std::cos(t) * std::sin(f) * std::sin(p), 1e-15);
    EXPECT_NEAR(z.y(), std::sin(p) * std::sin(t) - std::cos(p) * std::cos(t) * std::sin(f), 1e-15);
    EXPECT_NEAR(z.z(), std::cos(f) * std::cos(t), 1e-15);
  });
}

TEST(EulerZxy, RoundTripsInsideTheChart) {
  std::mt19937_64 rng(104);
  std::uniform_real_distribution<double> half(-kPi / 2 + 1e-3, kPi / 2 - 1e-3);
  std::uniform_real_distribution<double> full(-kPi + 1e-9, kPi);
  for (int k = 0; k < 2000; ++k) {
    const double phi = half(rng), theta = full(rng), psi = full(rng);
    const Eigen::Vector3d e = eulerZxyFromRotation(rotationZxy(phi, theta, psi));
    EXPECT_NEAR(e.x(), phi, 1e-12);
    EXPECT_NEAR(e.y(), theta, 1e-12);
    EXPECT_NEAR(e.z(), psi, 1e-12);
  }
  // Rotation → angles → rotation for arbitrary rotations (any chart, no singular roll).
  std::uniform_real_distribution<double> any(-10.0, 10.0);
  for (int k = 0; k < 500; ++k) {
    const Eigen::Matrix3d r = rotationZxy(any(rng), any(rng), any(rng));
    const Eigen::Vector3d e = eulerZxyFromRotation(r);
    EXPECT_LE(std::fabs(e.x()), kPi / 2);
    EXPECT_LT((rotationZxy(e.x(), e.y(), e.z()) - r).cwiseAbs().maxCoeff(), 1e-7);
  }
}

TEST(EulerZxy, SlightlyNonOrthogonalInputGivesNoNaN) {
  Eigen::Matrix3d r = rotationZxy(kPi / 2, 0.0, 0.0);
  r(2, 1) = 1.0 + 1e-15;
  EXPECT_TRUE(eulerZxyFromRotation(r).allFinite());
}

TEST(TiltAngle, IsTheAngleOfTheBodyZAxis) {
  EXPECT_EQ(tiltAngle(Eigen::Matrix3d::Identity()), 0.0);
  EXPECT_NEAR(tiltAngle(rotationZxy(0.0, 0.3, 1.2)), 0.3, 1e-15);
  EXPECT_NEAR(tiltAngle(rotationZxy(-0.4, 0.0, -2.0)), 0.4, 1e-15);
  EXPECT_NEAR(tiltAngle(rotationZxy(kPi, 0.0, 0.0)), kPi, 1e-15);
  // Yaw does not tilt; tiny tilts keep their digits.
  EXPECT_EQ(tiltAngle(rotationZxy(0.0, 0.0, 2.5)), 0.0);
  EXPECT_NEAR(tiltAngle(rotationZxy(1e-9, 0.0, 0.0)), 1e-9, 1e-22);
  std::mt19937_64 rng(105);
  std::uniform_real_distribution<double> angle(-1.2, 1.2);
  for (int k = 0; k < 500; ++k) {
    const double phi = angle(rng), theta = angle(rng);
    // cos(tilt) = (R·e₃)_z = cos φ·cos θ.
    EXPECT_NEAR(std::cos(tiltAngle(rotationZxy(phi, theta, angle(rng)))),
                std::cos(phi) * std::cos(theta), 1e-14);
  }
}

TEST(SmallAngleMap, IsPaperEquation6AndEquation7Literally) {
  const AccelerationMap map = makeMap(AttitudeModel::kSmallAngle, false);
  std::mt19937_64 rng(106);
  std::uniform_real_distribution<double> angle(-0.5, 0.5);
  std::uniform_real_distribution<double> thrust(0.05, 0.6);
  std::uniform_real_distribution<double> accel(-6.0, 6.0);
  for (double psi : yawAngles()) {
    for (int k = 0; k < 50; ++k) {
      const AttitudeThrust c{angle(rng), angle(rng), thrust(rng)};
      const Eigen::Vector3d a = map.toAcceleration(c, psi, 0.0);
      // Eq. (6).
      EXPECT_DOUBLE_EQ(a.x(), kG * (c.pitch_rad * std::cos(psi) + c.roll_rad * std::sin(psi)));
      EXPECT_DOUBLE_EQ(a.y(), kG * (c.pitch_rad * std::sin(psi) - c.roll_rad * std::cos(psi)));
      EXPECT_DOUBLE_EQ(a.z(), c.thrust_n / kMass_kg - kG);

      const Eigen::Vector3d u(accel(rng), accel(rng), accel(rng));
      const AttitudeThrust back = map.toAttitude(u, psi, 0.0);
      // Eq. (7).
      EXPECT_DOUBLE_EQ(back.roll_rad, (u.x() * std::sin(psi) - u.y() * std::cos(psi)) / kG);
      EXPECT_DOUBLE_EQ(back.pitch_rad, (u.x() * std::cos(psi) + u.y() * std::sin(psi)) / kG);
      EXPECT_DOUBLE_EQ(back.thrust_n, kMass_kg * (u.z() + kG));
    }
  }
}

struct MapCase {
  AttitudeModel model;
  bool measured;
  const char* name;
};

const MapCase kAllMaps[] = {
    {AttitudeModel::kSmallAngle, false, "small-angle"},
    {AttitudeModel::kSmallAngle, true, "small-angle, measured tilt"},
    {AttitudeModel::kExact, false, "exact"},
    {AttitudeModel::kExact, true, "exact, measured tilt"},
};

TEST(AccelerationMap, CommandRoundTripsForBothModels) {
  std::mt19937_64 rng(107);
  // |φ|, |θ| ≤ 0.55 rad keeps the tilt acos(cos φ cos θ) below 44°.
  std::uniform_real_distribution<double> angle(-0.55, 0.55);
  std::uniform_real_distribution<double> thrust(0.02, 0.6);
  std::uniform_real_distribution<double> tilt(0.0, 1.0);  // Beyond the 0.7 rad clamp, too.
  for (const MapCase& mc : kAllMaps) {
    const AccelerationMap map = makeMap(mc.model, mc.measured);
    for (double psi : yawAngles()) {
      for (int k = 0; k < 40; ++k) {
        const AttitudeThrust c{angle(rng), angle(rng), thrust(rng)};
        const double tilt_measured = tilt(rng);
        const AttitudeThrust back =
            map.toAttitude(map.toAcceleration(c, psi, tilt_measured), psi, tilt_measured);
        // Angles: 1e-12 rad (relative above 1 rad); thrust: 1e-12 relative.
        EXPECT_TRUE(near(back.roll_rad, c.roll_rad, 1e-12)) << mc.name << " psi=" << psi;
        EXPECT_TRUE(near(back.pitch_rad, c.pitch_rad, 1e-12)) << mc.name << " psi=" << psi;
        EXPECT_TRUE(nearRel(back.thrust_n, c.thrust_n, 1e-12)) << mc.name << " psi=" << psi;
      }
    }
  }
}

TEST(AccelerationMap, AccelerationRoundTripsForBothModels) {
  std::mt19937_64 rng(108);
  std::uniform_real_distribution<double> vertical_thrust(2.0, 15.0);  // t_z = a_z + g > 0.
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  std::uniform_real_distribution<double> tilt(0.0, 1.0);
  for (const MapCase& mc : kAllMaps) {
    const AccelerationMap map = makeMap(mc.model, mc.measured);
    for (double psi : yawAngles()) {
      for (int k = 0; k < 40; ++k) {
        // Horizontal part at most t_z per axis: the thrust vector within ~45°–55° of vertical.
        const double t_z = vertical_thrust(rng);
        const Eigen::Vector3d a(t_z * unit(rng), t_z * unit(rng), t_z - kG);
        const double tilt_measured = tilt(rng);
        const Eigen::Vector3d back =
            map.toAcceleration(map.toAttitude(a, psi, tilt_measured), psi, tilt_measured);
        // 1e-12 relative to the vector's size.
        EXPECT_LE((back - a).norm(), 1e-12 * a.norm()) << mc.name << " psi=" << psi;
      }
    }
  }
}

TEST(AccelerationMap, ExactModelIsTheRigidBodyRelationOfEquation3) {
  const AccelerationMap map = makeMap(AttitudeModel::kExact, false);
  std::mt19937_64 rng(109);
  std::uniform_real_distribution<double> angle(-1.2, 1.2);
  std::uniform_real_distribution<double> yaw(-kPi, kPi);
  std::uniform_real_distribution<double> thrust(0.0, 0.6);
  for (int k = 0; k < 2000; ++k) {
    const AttitudeThrust c{angle(rng), angle(rng), thrust(rng)};
    const double psi = yaw(rng);
    // Eq. (3): v̇ = −g·e₃ + R·[0, 0, ΣF_i]ᵀ/m with R from eq. (1) as printed.
    const Eigen::Vector3d truth =
        Eigen::Vector3d(0, 0, -kG) +
        paperEq1(c.roll_rad, c.pitch_rad, psi) * Eigen::Vector3d(0, 0, c.thrust_n) / kMass_kg;
    const Eigen::Vector3d a = map.toAcceleration(c, psi, 0.3);  // Tilt unused here.
    // Same formula, so equal up to the rounding of a few products (|a| ≈ 10 m/s²).
    EXPECT_LT((a - truth).cwiseAbs().maxCoeff(), 1e-14);
  }
}

TEST(AccelerationMap, MeasuredTiltTakesTheVerticalShareFromTheMeasurement) {
  for (AttitudeModel model : {AttitudeModel::kSmallAngle, AttitudeModel::kExact}) {
    const AccelerationMap map = makeMap(model, true);
    const AttitudeThrust c{0.2, -0.3, 0.4};
    const double tilt = 0.5;
    EXPECT_DOUBLE_EQ(map.toAcceleration(c, 0.7, tilt).z(),
                     std::cos(tilt) * c.thrust_n / kMass_kg - kG);
    // Clamped at max_compensated_tilt_rad, sign-blind.
    EXPECT_DOUBLE_EQ(map.verticalThrustShare(0.0, 0.0, 1.4), std::cos(0.7));
    EXPECT_DOUBLE_EQ(map.verticalThrustShare(0.0, 0.0, -0.2), std::cos(0.2));
    EXPECT_DOUBLE_EQ(map.verticalThrustShare(0.0, 0.0, std::nan("")), std::cos(0.7));
    // Hover at the measured tilt needs F = m·g / cos(tilt).
    const AttitudeThrust hover = map.toAttitude(Eigen::Vector3d(1.0, 0.0, 0.0), 0.0, tilt);
    EXPECT_NEAR(hover.thrust_n, kMass_kg * kG / std::cos(tilt), 1e-15);
  }
  EXPECT_EQ(makeMap(AttitudeModel::kSmallAngle, false).verticalThrustShare(0.3, 0.4, 0.9), 1.0);
  EXPECT_DOUBLE_EQ(makeMap(AttitudeModel::kExact, false).verticalThrustShare(0.3, 0.4, 0.9),
                   std::cos(0.3) * std::cos(0.4));
}

// The small-angle model takes all of F as vertical thrust (eq. (6): a_z = F/m − g); the vehicle
// gets F·cos(tilt). At 30° pitch with hover thrust F = m·g it believes a_z = 0 while the truth is
// −g(1 − cos 30°) = −1.31 m/s²: it overstates the vertical thrust acceleration t_z = a_z + g by
// 1 − cos 30° = 13.4 % of what it believes, 1/cos 30° − 1 = 15.5 % of the true value.
TEST(AccelerationMap, SmallAngleMisjudgesVerticalThrustByOver13PercentAt30Degrees) {
  const AccelerationMap small = makeMap(AttitudeModel::kSmallAngle, false);
  const AccelerationMap exact = makeMap(AttitudeModel::kExact, false);
  const double pitch = 30.0 * kPi / 180.0;
  const AttitudeThrust hover_thrust{0.0, pitch, kMass_kg * kG};
  const Eigen::Vector3d a_small = small.toAcceleration(hover_thrust, 0.0, 0.0);
  const Eigen::Vector3d a_exact = exact.toAcceleration(hover_thrust, 0.0, 0.0);
  EXPECT_NEAR(a_small.z(), 0.0, 1e-12);
  EXPECT_NEAR(a_exact.z(), -kG * (1.0 - std::sqrt(3.0) / 2.0), 1e-12);  // −1.3143 m/s².
  const double tz_small = a_small.z() + kG, tz_exact = a_exact.z() + kG;
  const double of_believed = (tz_small - tz_exact) / tz_small;
  const double of_true = (tz_small - tz_exact) / tz_exact;
  EXPECT_NEAR(of_believed, 1.0 - std::sqrt(3.0) / 2.0, 1e-12);  // 0.13397
  EXPECT_NEAR(of_true, 2.0 / std::sqrt(3.0) - 1.0, 1e-12);      // 0.15470
  EXPECT_GT(of_believed, 0.13);
  EXPECT_GT(of_true, 0.15);
  // The same flight also misjudges the horizontal acceleration: g·θ = 5.137 vs g·sin θ = 4.905.
  EXPECT_NEAR(a_small.x(), kG * pitch, 1e-12);
  EXPECT_NEAR(a_exact.x(), kG * 0.5, 1e-12);
  EXPECT_GT(a_small.x() / a_exact.x() - 1.0, 0.047);
}

TEST(AccelerationMap, SignConventions) {
  for (const MapCase& mc : kAllMaps) {
    const AccelerationMap map = makeMap(mc.model, mc.measured);
    const double f = kMass_kg * kG;
    // ψ = 0: positive pitch → +x, positive roll → −y.
    Eigen::Vector3d a = map.toAcceleration({0.0, 0.2, f}, 0.0, 0.2);
    EXPECT_GT(a.x(), 1.0) << mc.name;
    EXPECT_NEAR(a.y(), 0.0, 1e-15) << mc.name;
    a = map.toAcceleration({0.2, 0.0, f}, 0.0, 0.2);
    EXPECT_LT(a.y(), -1.0) << mc.name;
    EXPECT_NEAR(a.x(), 0.0, 1e-15) << mc.name;
    // ψ = 90°: positive pitch → +y (the nose points along +y), positive roll → +x.
    a = map.toAcceleration({0.0, 0.2, f}, kPi / 2, 0.2);
    EXPECT_GT(a.y(), 1.0) << mc.name;
    EXPECT_NEAR(a.x(), 0.0, 1e-15) << mc.name;
    a = map.toAcceleration({0.2, 0.0, f}, kPi / 2, 0.2);
    EXPECT_GT(a.x(), 1.0) << mc.name;
    // And back: an acceleration along +x at ψ = 0 asks for positive pitch, along −y for roll.
    EXPECT_GT(map.toAttitude(Eigen::Vector3d(2.0, 0.0, 0.0), 0.0, 0.2).pitch_rad, 0.1);
    EXPECT_GT(map.toAttitude(Eigen::Vector3d(0.0, -2.0, 0.0), 0.0, 0.2).roll_rad, 0.1);
  }
}

TEST(AccelerationMap, NoUpwardThrustGivesLevelZeroThrust) {
  for (const MapCase& mc : kAllMaps) {
    const AccelerationMap map = makeMap(mc.model, mc.measured);
    for (double a_z : {-kG, -kG - 1.0, -100.0}) {
      const AttitudeThrust c = map.toAttitude(Eigen::Vector3d(3.0, -2.0, a_z), 0.4, 0.1);
      EXPECT_EQ(c.roll_rad, 0.0) << mc.name;
      EXPECT_EQ(c.pitch_rad, 0.0) << mc.name;
      EXPECT_EQ(c.thrust_n, 0.0) << mc.name;
    }
  }
}

TEST(AccelerationMap, NonFiniteInputGivesFiniteOutput) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  for (const MapCase& mc : kAllMaps) {
    const AccelerationMap map = makeMap(mc.model, mc.measured);
    for (double bad : {nan, inf, -inf}) {
      for (int axis = 0; axis < 3; ++axis) {
        Eigen::Vector3d a(1.0, -1.0, 0.5);
        a(axis) = bad;
        const AttitudeThrust c = map.toAttitude(a, 0.3, 0.2);
        EXPECT_EQ(c.roll_rad, 0.0) << mc.name;
        EXPECT_EQ(c.pitch_rad, 0.0) << mc.name;
        EXPECT_EQ(c.thrust_n, 0.0) << mc.name;
      }
      const AttitudeThrust from_bad_yaw = map.toAttitude(Eigen::Vector3d(1, 1, 1), bad, 0.2);
      EXPECT_EQ(from_bad_yaw.thrust_n, 0.0) << mc.name;
      const AttitudeThrust from_bad_tilt = map.toAttitude(Eigen::Vector3d(1, 1, 1), 0.3, bad);
      EXPECT_TRUE(std::isfinite(from_bad_tilt.roll_rad) && std::isfinite(from_bad_tilt.pitch_rad) &&
                  std::isfinite(from_bad_tilt.thrust_n))
          << mc.name;
      if (mc.measured) {
        EXPECT_EQ(from_bad_tilt.thrust_n, 0.0) << mc.name;
      }

      const Eigen::Vector3d free_fall(0.0, 0.0, -kG);
      EXPECT_EQ(map.toAcceleration({bad, 0.1, 0.3}, 0.0, 0.2), free_fall) << mc.name;
      EXPECT_EQ(map.toAcceleration({0.1, bad, 0.3}, 0.0, 0.2), free_fall) << mc.name;
      EXPECT_EQ(map.toAcceleration({0.1, 0.1, bad}, 0.0, 0.2), free_fall) << mc.name;
      EXPECT_EQ(map.toAcceleration({0.1, 0.1, 0.3}, bad, 0.2), free_fall) << mc.name;
      EXPECT_TRUE(map.toAcceleration({0.1, 0.1, 0.3}, 0.0, bad).allFinite()) << mc.name;
    }
    // Finite but overflowing input.
    const AttitudeThrust huge = map.toAttitude(Eigen::Vector3d(1e308, 1e308, 1.0), 0.3, 0.2);
    EXPECT_TRUE(std::isfinite(huge.roll_rad) && std::isfinite(huge.pitch_rad) &&
                std::isfinite(huge.thrust_n))
        << mc.name;
  }
  // An unset mass (0) must not divide by zero.
  AccelerationMap unset;
  EXPECT_EQ(unset.toAttitude(Eigen::Vector3d(1, 1, 1), 0.0, 0.0).thrust_n, 0.0);
  EXPECT_TRUE(unset.toAcceleration({0.1, 0.1, 0.3}, 0.0, 0.0).allFinite());
}

}  // namespace
}  // namespace cbf_teleop
