// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
// StateEstimator: Kalman filter on mocap poses (constant velocity, optionally with the tilt's
// level-flight acceleration as input), outlier gate, restarts.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "cbf_teleop/core/attitude_map.h"
#include "cbf_teleop/core/state_estimator.h"

namespace cbf_teleop {
namespace {

constexpr double kNan = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kDt = 0.01;  // 100 Hz mocap

StateEstimatorParams params() {
  StateEstimatorParams p;
  p.position_noise_m = 0.001;
  p.acceleration_noise_mps2 = 2.0;
  p.max_speed_mps = 5.0;
  p.jump_margin_m = 0.02;
  p.max_rotation_rate_radps = 1000.0 * M_PI / 180.0;
  p.rotation_jump_margin_rad = 10.0 * M_PI / 180.0;
  p.max_gap_s = 0.1;
  p.coast_after_s = 0.1;
  p.coast_acceleration_error_mps2 = 1.0;
  p.max_stamp_lead_s = 0.05;
  return p;
}

const Eigen::Quaterniond kLevel = Eigen::Quaterniond::Identity();

double wrapAngle(double a) { return std::atan2(std::sin(a), std::cos(a)); }

/// Feeds a constant-velocity trajectory p(t) = p0 + v·t at 100 Hz from t = 0 to t_end.
void feedConstantVelocity(StateEstimator* est, const Eigen::Vector3d& p0, const Eigen::Vector3d& v,
                          double t_end, double noise_m, std::mt19937_64* rng) {
  std::normal_distribution<double> noise(0.0, noise_m);
  const int n = static_cast<int>(std::lround(t_end / kDt));
  for (int k = 0; k <= n; ++k) {
    const double t = k * kDt;
    Eigen::Vector3d p = p0 + v * t;
    if (noise_m > 0.0) p += Eigen::Vector3d(noise(*rng), noise(*rng), noise(*rng));
    ASSERT_EQ(est->addPose(t, p, kLevel), PoseCheck::kAccepted) << "k = " << k;
  }
}

// ---------------------------------------------------------------------------------------------
// Filtering.
// ---------------------------------------------------------------------------------------------

TEST(StateEstimator, RecoversConstantVelocityWithoutNoise) {
  StateEstimator est(params());
  const Eigen::Vector3d p0(0.1, 0.2, 0.8);
  const Eigen::Vector3d v(0.5, -0.3, 0.2);
  feedConstantVelocity(&est, p0, v, 1.0, 0.0, nullptr);
  ASSERT_TRUE(est.initialized());
  const VehicleState s = est.predict(1.0);
  EXPECT_LT((s.velocity_mps - v).norm(), 1e-6);
  EXPECT_LT((s.position_m - (p0 + v)).norm(), 1e-8);
}

TEST(StateEstimator, RecoversConstantVelocityWithMillimetreNoise) {
  std::mt19937_64 rng(20260613);
  const Eigen::Vector3d velocities[] = {
      {0.5, -0.3, 0.2}, {-2.0, 1.0, 0.0}, {0.0, 0.0, -0.8}, {3.0, 2.5, 1.0}};
  for (const Eigen::Vector3d& v : velocities) {
    SCOPED_TRACE("v = " + std::to_string(v.x()) + ", " + std::to_string(v.y()) + ", " +
                 std::to_string(v.z()));
    StateEstimator est(params());
    const Eigen::Vector3d p0(-0.4, 0.3, 0.7);
    feedConstantVelocity(&est, p0, v, 1.0, 0.001, &rng);
    const VehicleState s = est.predict(1.0);
    // σ_v of this filter in steady state is about 3 cm/s per axis; an estimator that ignores the
    // velocity (or lags it) is off by the full |v| ≥ 0.6 m/s.
    EXPECT_LT((s.velocity_mps - v).norm(), 0.12);
    EXPECT_LT((s.position_m - (p0 + v)).norm(), 0.004);
  }
}

TEST(StateEstimator, PredictExtrapolatesForLatency) {
  StateEstimator est(params());
  const Eigen::Vector3d p0(0.0, 0.0, 0.8);
  const Eigen::Vector3d v(1.0, -0.5, 0.25);
  feedConstantVelocity(&est, p0, v, 0.5, 0.0, nullptr);
  const VehicleState now = est.predict(0.5);
  const VehicleState ahead = est.predict(0.51);
  EXPECT_LT((ahead.position_m - (p0 + v * 0.51)).norm(), 1e-7);
  EXPECT_LT((ahead.position_m - now.position_m - 0.01 * now.velocity_mps).norm(), 1e-12);
  EXPECT_EQ(ahead.velocity_mps, now.velocity_mps);
  const VehicleState far = est.predict(0.53);
  EXPECT_LT((far.position_m - (p0 + v * 0.53)).norm(), 1e-7);
}

TEST(StateEstimator, PredictBeforeTheLastStampReturnsTheFilteredState) {
  StateEstimator est(params());
  feedConstantVelocity(&est, Eigen::Vector3d(0.0, 0.0, 0.8), Eigen::Vector3d(1.0, 0.0, 0.0), 0.5,
                       0.0, nullptr);
  const VehicleState at = est.predict(0.5);
  const VehicleState before = est.predict(0.4);
  EXPECT_EQ(before.position_m, at.position_m);
  EXPECT_EQ(before.velocity_mps, at.velocity_mps);
  EXPECT_NEAR(at.position_m.x(), 0.5, 1e-8);
}

/// Feeds a level turn at 100 Hz: radius r about the origin, speed v, height 0.8 m, attitude
/// tilted so that thrust = m·g vertically supplies the centripetal acceleration. Returns the
/// true velocity at t_end.
Eigen::Vector3d feedLevelTurn(StateEstimator* est, double radius_m, double speed_mps,
                              double t_end) {
  const double w = speed_mps / radius_m;
  const int n = static_cast<int>(std::lround(t_end / kDt));
  Eigen::Vector3d v;
  for (int k = 0; k <= n; ++k) {
    const double t = k * kDt;
    const Eigen::Vector3d radial(std::cos(w * t), std::sin(w * t), 0.0);
    const Eigen::Vector3d p = radius_m * radial + Eigen::Vector3d(0.0, 0.0, 0.8);
    v = speed_mps * Eigen::Vector3d(-radial.y(), radial.x(), 0.0);
    const Eigen::Vector3d thrust_dir =
        (-speed_mps * w * radial + kGravity_mps2 * Eigen::Vector3d::UnitZ()).normalized();
    const Eigen::Quaterniond q =
        Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), thrust_dir);
    EXPECT_EQ(est->addPose(t, p, q), PoseCheck::kAccepted) << "k = " << k;
  }
  return v;
}

TEST(StateEstimator, TiltAccelerationRemovesTheVelocityLagInATurn) {
  // The tube's case: 0.5 m/s on a 0.6 m radius (0.42 m/s² centripetal).
  StateEstimatorParams with = params();
  with.tilt_acceleration = true;
  StateEstimator cv(params()), tilt(with);
  const Eigen::Vector3d v_cv = feedLevelTurn(&cv, 0.6, 0.5, 3.0);
  const Eigen::Vector3d v_tilt = feedLevelTurn(&tilt, 0.6, 0.5, 3.0);
  const double w = 0.5 / 0.6;
  const Eigen::Vector3d radial(std::cos(w * 3.0), std::sin(w * 3.0), 0.0);
  // Constant velocity: the estimate points where the vehicle was, i.e. outwards at the current
  // position: the inner wall looks to recede.
  const double outward_cv = (cv.predict(3.0).velocity_mps - v_cv).dot(radial);
  EXPECT_GT(outward_cv, 0.005);
  // With the attitude as input the lag is gone (to the filter's discretisation).
  EXPECT_LT((tilt.predict(3.0).velocity_mps - v_tilt).norm(), 0.2 * outward_cv);
  EXPECT_LT((tilt.predict(3.0).velocity_mps - v_tilt).norm(), 0.002);
}

TEST(StateEstimator, TiltAccelerationPredictsAheadWithTheInput) {
  StateEstimatorParams with = params();
  with.tilt_acceleration = true;
  StateEstimator est(with);
  feedLevelTurn(&est, 0.6, 0.5, 1.0);
  const VehicleState now = est.predict(1.0);
  const VehicleState ahead = est.predict(1.1);
  const double w = 0.5 / 0.6;
  const Eigen::Vector3d inward = -Eigen::Vector3d(std::cos(w * 1.0), std::sin(w * 1.0), 0.0);
  // Δv = a·Δt with a = 0.42 m/s² towards the centre; Δp = v Δt + ½ a Δt².
  const Eigen::Vector3d a = 0.5 * w * inward;
  EXPECT_LT((ahead.velocity_mps - now.velocity_mps - 0.1 * a).norm(), 1e-6);
  EXPECT_LT((ahead.position_m - now.position_m - 0.1 * now.velocity_mps - 0.005 * a).norm(), 1e-6);
}

TEST(StateEstimator, TiltAccelerationIsTheConstantVelocityFilterWhenLevel) {
  StateEstimatorParams with = params();
  with.tilt_acceleration = true;
  StateEstimator cv(params()), tilt(with);
  std::mt19937_64 rng_a(7), rng_b(7);
  feedConstantVelocity(&cv, Eigen::Vector3d(0.1, 0.2, 0.8), Eigen::Vector3d(0.4, -0.2, 0.1), 1.0,
                       0.001, &rng_a);
  feedConstantVelocity(&tilt, Eigen::Vector3d(0.1, 0.2, 0.8), Eigen::Vector3d(0.4, -0.2, 0.1), 1.0,
                       0.001, &rng_b);
  EXPECT_EQ(cv.predict(1.05).position_m, tilt.predict(1.05).position_m);
  EXPECT_EQ(cv.predict(1.05).velocity_mps, tilt.predict(1.05).velocity_mps);
}

TEST(StateEstimator, TiltAccelerationIsNotUsedBeyondFortyFiveDegrees) {
  // Upside down or on its side (a crash, a marker set that flipped) must not extrapolate g·tan.
  StateEstimatorParams with = params();
  with.tilt_acceleration = true;
  for (double tilt_deg : {46.0, 89.0, 90.0, 135.0, 180.0}) {
    SCOPED_TRACE(tilt_deg);
    StateEstimator est(with);
    const Eigen::Quaterniond q(
        Eigen::AngleAxisd(tilt_deg * M_PI / 180.0, Eigen::Vector3d::UnitX()));
    for (int k = 0; k <= 50; ++k) {
      ASSERT_EQ(est.addPose(k * kDt, Eigen::Vector3d(0.0, 0.0, 0.5), q), PoseCheck::kAccepted);
    }
    const VehicleState s = est.predict(0.6);
    EXPECT_TRUE(s.velocity_mps.allFinite());
    EXPECT_LT(s.velocity_mps.norm(), 1e-9);
    EXPECT_LT((s.position_m - Eigen::Vector3d(0.0, 0.0, 0.5)).norm(), 1e-9);
  }
}

TEST(StateEstimator, VerticalProcessNoiseIsItsOwn) {
  // A thrust step: 3 m/s² up from rest, noise-free, with x moving at constant velocity. The
  // vertical filter with more process noise follows the climb closer; x is untouched by it.
  StateEstimatorParams slow = params(), fast = params();
  slow.acceleration_noise_mps2 = fast.acceleration_noise_mps2 = 1.0;
  fast.vertical_acceleration_noise_mps2 = 3.0;
  StateEstimator a(slow), b(fast);
  for (int k = 0; k <= 50; ++k) {
    const double t = k * kDt;
    const Eigen::Vector3d p(0.2 * t, 0.0, 0.8 + 1.5 * t * t);
    ASSERT_EQ(a.addPose(t, p, kLevel), PoseCheck::kAccepted);
    ASSERT_EQ(b.addPose(t, p, kLevel), PoseCheck::kAccepted);
  }
  const double vz_true = 3.0 * 0.5;
  const double lag_slow = vz_true - a.predict(0.5).velocity_mps.z();
  const double lag_fast = vz_true - b.predict(0.5).velocity_mps.z();
  EXPECT_GT(lag_slow, 0.0);
  EXPECT_LT(lag_fast, 0.6 * lag_slow);
  EXPECT_EQ(a.predict(0.5).velocity_mps.x(), b.predict(0.5).velocity_mps.x());
  EXPECT_EQ(a.predict(0.5).position_m.head<2>(), b.predict(0.5).position_m.head<2>());
  // 0 means "as horizontal": the same filter as leaving it out.
  StateEstimatorParams zero = slow;
  zero.vertical_acceleration_noise_mps2 = 0.0;
  EXPECT_TRUE(zero.validate().empty());
}

TEST(StateEstimator, InitializedAfterTwoPoses) {
  StateEstimator est(params());
  EXPECT_FALSE(est.initialized());
  ASSERT_EQ(est.addPose(1.0, Eigen::Vector3d(0.1, 0.2, 0.3), kLevel), PoseCheck::kAccepted);
  EXPECT_FALSE(est.initialized());
  const VehicleState first = est.predict(1.0);
  EXPECT_EQ(first.position_m, Eigen::Vector3d(0.1, 0.2, 0.3));
  ASSERT_EQ(est.addPose(1.01, Eigen::Vector3d(0.11, 0.2, 0.3), kLevel), PoseCheck::kAccepted);
  EXPECT_TRUE(est.initialized());
  // The second pose moved +x: the velocity estimate points that way.
  EXPECT_GT(est.predict(1.01).velocity_mps.x(), 0.0);
}

TEST(StateEstimator, AgeIsTimeSinceTheNewestAcceptedPose) {
  StateEstimator est(params());
  EXPECT_EQ(est.ageS(0.0), kInf);
  ASSERT_EQ(est.addPose(2.0, Eigen::Vector3d(0.0, 0.0, 1.0), kLevel), PoseCheck::kAccepted);
  EXPECT_NEAR(est.ageS(2.05), 0.05, 1e-12);
  ASSERT_EQ(est.addPose(2.01, Eigen::Vector3d(0.0, 0.0, 1.0), kLevel), PoseCheck::kAccepted);
  EXPECT_NEAR(est.ageS(2.05), 0.04, 1e-12);
  // A rejected pose does not refresh the age.
  EXPECT_EQ(est.addPose(2.02, Eigen::Vector3d(kNan, 0.0, 1.0), kLevel), PoseCheck::kNonFinite);
  EXPECT_NEAR(est.ageS(2.05), 0.04, 1e-12);
  est.reset();
  EXPECT_EQ(est.ageS(2.05), kInf);
  EXPECT_FALSE(est.initialized());
}

// ---------------------------------------------------------------------------------------------
// Gate.
// ---------------------------------------------------------------------------------------------

/// An estimator with 0.5 s of a vehicle at rest at (0.2, −0.1, 0.8), last stamp 0.5.
StateEstimator settled() {
  StateEstimator est(params());
  for (int k = 0; k <= 50; ++k) {
    EXPECT_EQ(est.addPose(k * kDt, Eigen::Vector3d(0.2, -0.1, 0.8), kLevel), PoseCheck::kAccepted);
  }
  return est;
}

void expectStateUnchanged(const StateEstimator& est, const VehicleState& before, double t) {
  const VehicleState after = est.predict(t);
  EXPECT_EQ(after.position_m, before.position_m);
  EXPECT_EQ(after.velocity_mps, before.velocity_mps);
  EXPECT_EQ(after.yaw_rad, before.yaw_rad);
  EXPECT_EQ(after.tilt_rad, before.tilt_rad);
}

TEST(StateEstimator, RejectsNonFinitePoses) {
  const Eigen::Vector3d p(0.2, -0.1, 0.8);
  for (double bad : {kNan, kInf, -kInf}) {
    StateEstimator est = settled();
    const VehicleState before = est.predict(0.5);
    EXPECT_EQ(est.addPose(bad, p, kLevel), PoseCheck::kNonFinite);
    for (int i = 0; i < 3; ++i) {
      Eigen::Vector3d q = p;
      q[i] = bad;
      EXPECT_EQ(est.addPose(0.51, q, kLevel), PoseCheck::kNonFinite) << "axis " << i;
    }
    for (int i = 0; i < 4; ++i) {
      Eigen::Quaterniond q = kLevel;
      q.coeffs()[i] = bad;
      EXPECT_EQ(est.addPose(0.51, p, q), PoseCheck::kNonFinite) << "coefficient " << i;
    }
    EXPECT_EQ(est.consecutiveRejections(), 8);
    expectStateUnchanged(est, before, 0.5);
    EXPECT_NEAR(est.ageS(0.51), 0.01, 1e-12);
  }
}

TEST(StateEstimator, NonFiniteFirstPoseIsRejected) {
  StateEstimator est(params());
  EXPECT_EQ(est.addPose(0.0, Eigen::Vector3d(kNan, 0.0, 0.0), kLevel), PoseCheck::kNonFinite);
  EXPECT_EQ(est.ageS(0.0), kInf);
  EXPECT_EQ(est.consecutiveRejections(), 1);
}

TEST(StateEstimator, RejectsBadQuaternions) {
  StateEstimator est = settled();
  const Eigen::Vector3d p(0.2, -0.1, 0.8);
  const VehicleState before = est.predict(0.5);
  EXPECT_EQ(est.addPose(0.51, p, Eigen::Quaterniond(0.0, 0.0, 0.0, 0.0)),
            PoseCheck::kBadQuaternion);
  EXPECT_EQ(est.addPose(0.51, p, Eigen::Quaterniond(1.2, 0.0, 0.0, 0.0)),
            PoseCheck::kBadQuaternion);
  EXPECT_EQ(est.addPose(0.51, p, Eigen::Quaterniond(0.5, 0.5, 0.0, 0.0)),  // norm 0.707
            PoseCheck::kBadQuaternion);
  EXPECT_EQ(est.consecutiveRejections(), 3);
  expectStateUnchanged(est, before, 0.5);
  // Close to unit norm is accepted (and normalised).
  EXPECT_EQ(est.addPose(0.51, p, Eigen::Quaterniond(1.05, 0.0, 0.0, 0.0)), PoseCheck::kAccepted);
  EXPECT_EQ(est.consecutiveRejections(), 0);
  EXPECT_NEAR(est.predict(0.51).tilt_rad, 0.0, 1e-12);
}

TEST(StateEstimator, RejectsDuplicateAndOutOfOrderStamps) {
  StateEstimator est = settled();
  const VehicleState before = est.predict(0.5);
  EXPECT_EQ(est.addPose(0.5, Eigen::Vector3d(0.2, -0.1, 0.8), kLevel), PoseCheck::kNotNewer);
  EXPECT_EQ(est.addPose(0.45, Eigen::Vector3d(0.2, -0.1, 0.8), kLevel), PoseCheck::kNotNewer);
  EXPECT_EQ(est.addPose(-1.0, Eigen::Vector3d(0.2, -0.1, 0.8), kLevel), PoseCheck::kNotNewer);
  EXPECT_EQ(est.consecutiveRejections(), 3);
  expectStateUnchanged(est, before, 0.5);
  EXPECT_EQ(est.addPose(0.51, Eigen::Vector3d(0.2, -0.1, 0.8), kLevel), PoseCheck::kAccepted);
}

TEST(StateEstimator, RejectsStampsTooFarAheadOfTheClock) {
  // One pose stamped 1 h ahead (a mocap machine with a wrong clock) must not become the newest
  // stamp: every later pose would then be "not newer" and the pose lost for an hour.
  StateEstimator est = settled();
  const VehicleState before = est.predict(0.5);
  const Eigen::Vector3d p(0.2, -0.1, 0.8);
  EXPECT_EQ(est.addPose(0.51 + 3600.0, p, kLevel, 0.51), PoseCheck::kAheadOfClock);
  EXPECT_EQ(est.addPose(0.52 + 0.3, p, kLevel, 0.52), PoseCheck::kAheadOfClock);  // 0.3 s ahead
  EXPECT_EQ(est.addPose(0.53 + 0.05 + 1e-9, p, kLevel, 0.53), PoseCheck::kAheadOfClock);
  EXPECT_EQ(est.consecutiveRejections(), 3);
  expectStateUnchanged(est, before, 0.5);
  EXPECT_NEAR(est.ageS(0.53), 0.03, 1e-12);  // the last accepted stamp is still 0.5
  // The next pose on the right clock is accepted; so is one within max_stamp_lead_s (a clock a
  // little late), which then has a negative age.
  EXPECT_EQ(est.addPose(0.54, p, kLevel, 0.54), PoseCheck::kAccepted);
  EXPECT_EQ(est.addPose(0.55 + 0.05, p, kLevel, 0.55), PoseCheck::kAccepted);
  EXPECT_NEAR(est.ageS(0.55), -0.05, 1e-12);
  // A non-finite clock rejects as ahead; a non-finite stamp stays non-finite.
  EXPECT_EQ(est.addPose(0.7, p, kLevel, kNan), PoseCheck::kAheadOfClock);
  EXPECT_EQ(est.addPose(kNan, p, kLevel, 0.7), PoseCheck::kNonFinite);
  // Stamps behind the clock are not this check's business (they only age).
  EXPECT_EQ(est.addPose(0.61, p, kLevel, 100.0), PoseCheck::kAccepted);
}

TEST(StateEstimator, RejectsJumps) {
  StateEstimator est = settled();
  const VehicleState before = est.predict(0.5);
  // 1 m in 10 ms with max_speed 5 m/s (allowed: 5·0.01 + 0.02 = 0.07 m).
  EXPECT_EQ(est.addPose(0.51, Eigen::Vector3d(1.2, -0.1, 0.8), kLevel), PoseCheck::kJump);
  EXPECT_EQ(est.addPose(0.52, Eigen::Vector3d(0.2, -0.1, -0.2), kLevel), PoseCheck::kJump);
  EXPECT_EQ(est.addPose(0.53, Eigen::Vector3d(0.2, 0.9, 0.8), kLevel), PoseCheck::kJump);
  // Just over the gate at 10 ms: 0.075 m along a diagonal.
  const Eigen::Vector3d diag = Eigen::Vector3d(1.0, 1.0, 1.0).normalized();
  EXPECT_EQ(est.addPose(0.51 + 1e-9, Eigen::Vector3d(0.2, -0.1, 0.8) + 0.08 * diag, kLevel),
            PoseCheck::kJump);
  EXPECT_EQ(est.consecutiveRejections(), 4);
  expectStateUnchanged(est, before, 0.5);
}

TEST(StateEstimator, JumpGateIncludesTheMargin) {
  // 6.5 cm in 10 ms: more than max_speed·Δt = 5 cm, within it plus the 2 cm margin.
  StateEstimator est = settled();
  EXPECT_EQ(est.addPose(0.51, Eigen::Vector3d(0.2, -0.1, 0.8 + 0.065), kLevel),
            PoseCheck::kAccepted);
}

TEST(StateEstimator, AcceptsPlausibleMotionAfterAnOutlier) {
  StateEstimator est = settled();
  ASSERT_EQ(est.addPose(0.51, Eigen::Vector3d(1.2, -0.1, 0.8), kLevel), PoseCheck::kJump);
  ASSERT_EQ(est.consecutiveRejections(), 1);
  // 4 cm in 20 ms since the last accepted pose: within 5·0.02 + 0.02 = 0.12 m.
  EXPECT_EQ(est.addPose(0.52, Eigen::Vector3d(0.24, -0.1, 0.8), kLevel), PoseCheck::kAccepted);
  EXPECT_EQ(est.consecutiveRejections(), 0);
  EXPECT_TRUE(est.initialized());
  // The outlier did not enter the filter: the estimate moved toward 0.24, not toward 1.2.
  const double x = est.predict(0.52).position_m.x();
  EXPECT_GT(x, 0.2);
  EXPECT_LT(x, 0.25);
}

TEST(StateEstimator, GateGrowsWithTimeSinceTheLastAcceptedPose) {
  // 0.3 m is a jump 10 ms after the last accepted pose but plausible 60 ms after it
  // (5·0.06 + 0.02 = 0.32 m).
  StateEstimator est = settled();
  const Eigen::Vector3d far(0.5, -0.1, 0.8);
  for (int k = 1; k <= 5; ++k) {
    EXPECT_EQ(est.addPose(0.5 + k * kDt, far, kLevel), PoseCheck::kJump) << k;
  }
  EXPECT_EQ(est.consecutiveRejections(), 5);
  EXPECT_EQ(est.addPose(0.56, far, kLevel), PoseCheck::kAccepted);
  EXPECT_EQ(est.consecutiveRejections(), 0);
  EXPECT_TRUE(est.initialized());
}

TEST(StateEstimator, PersistentTeleportIsAcceptedAsARestartAfterTheGap) {
  // The rigid body really moved by 1 m (re-identified): every pose is a jump until max_gap_s has
  // passed since the last accepted one; then the filter restarts there.
  StateEstimator est = settled();
  const Eigen::Vector3d there(1.2, -0.1, 0.8);
  int k = 1;
  for (; 0.5 + k * kDt <= 0.5 + params().max_gap_s - 1e-9; ++k) {
    EXPECT_EQ(est.addPose(0.5 + k * kDt, there, kLevel), PoseCheck::kJump) << k;
  }
  EXPECT_EQ(est.consecutiveRejections(), k - 1);
  // Next pose is more than max_gap_s after the last accepted one.
  EXPECT_EQ(est.addPose(0.5 + params().max_gap_s + 0.005, there, kLevel), PoseCheck::kAccepted);
  EXPECT_FALSE(est.initialized());
  EXPECT_EQ(est.predict(0.7).position_m, there);
  EXPECT_EQ(est.predict(0.7).velocity_mps, Eigen::Vector3d::Zero());
}

TEST(StateEstimator, GapRestartsTheFilter) {
  StateEstimator est(params());
  feedConstantVelocity(&est, Eigen::Vector3d(0.0, 0.0, 0.8), Eigen::Vector3d(1.0, 0.0, 0.0), 0.5,
                       0.0, nullptr);
  ASSERT_TRUE(est.initialized());
  ASSERT_GT(est.predict(0.5).velocity_mps.x(), 0.9);
  // 0.2 s without a pose (max_gap_s = 0.1): the next pose restarts the filter at its position,
  // at rest.
  const Eigen::Vector3d p(0.6, 0.0, 0.8);
  EXPECT_EQ(est.addPose(0.7, p, kLevel), PoseCheck::kAccepted);
  EXPECT_FALSE(est.initialized());
  EXPECT_EQ(est.predict(0.7).position_m, p);
  EXPECT_EQ(est.predict(0.7).velocity_mps, Eigen::Vector3d::Zero());
  EXPECT_EQ(est.addPose(0.71, Eigen::Vector3d(0.61, 0.0, 0.8), kLevel), PoseCheck::kAccepted);
  EXPECT_TRUE(est.initialized());
}

TEST(StateEstimator, GapJustBelowTheLimitDoesNotRestart) {
  StateEstimator est(params());
  feedConstantVelocity(&est, Eigen::Vector3d(0.0, 0.0, 0.8), Eigen::Vector3d(1.0, 0.0, 0.0), 0.5,
                       0.0, nullptr);
  EXPECT_EQ(est.addPose(0.59, Eigen::Vector3d(0.59, 0.0, 0.8), kLevel), PoseCheck::kAccepted);
  EXPECT_TRUE(est.initialized());
  EXPECT_GT(est.predict(0.59).velocity_mps.x(), 0.9);
}

// ---------------------------------------------------------------------------------------------
// Orientation gate.
// ---------------------------------------------------------------------------------------------

Eigen::Quaterniond yawed(double yaw_rad) {
  return Eigen::Quaterniond(Eigen::AngleAxisd(yaw_rad, Eigen::Vector3d::UnitZ()));
}

TEST(StateEstimator, YawFlippingEveryOtherFrameIsRejectedAndTheYawHolds) {
  // GIVEN a settled vehicle at yaw 0, WHEN every other frame reports the yaw turned by 180°
  // (a rigid body whose markers are symmetric), THEN those frames are rejected as orientation
  // jumps, the others accepted, and the estimated yaw never leaves 0.
  StateEstimator est = settled();
  const Eigen::Vector3d p(0.2, -0.1, 0.8);
  for (int k = 1; k <= 100; ++k) {
    const bool flipped = k % 2 == 1;
    const PoseCheck check = est.addPose(0.5 + k * kDt, p, yawed(flipped ? M_PI : 0.0));
    EXPECT_EQ(check, flipped ? PoseCheck::kOrientationJump : PoseCheck::kAccepted) << k;
    EXPECT_NEAR(est.predict(0.5 + k * kDt).yaw_rad, 0.0, 1e-12) << k;
  }
}

TEST(StateEstimator, UpsideDownEveryOtherFrameIsRejected) {
  StateEstimator est = settled();
  const Eigen::Vector3d p(0.2, -0.1, 0.8);
  const Eigen::Quaterniond upside_down(Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()));
  for (int k = 1; k <= 100; ++k) {
    const bool bad = k % 2 == 1;
    EXPECT_EQ(est.addPose(0.5 + k * kDt, p, bad ? upside_down : kLevel),
              bad ? PoseCheck::kOrientationJump : PoseCheck::kAccepted)
        << k;
    EXPECT_NEAR(est.predict(0.5 + k * kDt).tilt_rad, 0.0, 1e-12) << k;
  }
  EXPECT_STREQ(toString(PoseCheck::kOrientationJump), "orientation jump no vehicle can make");
}

TEST(StateEstimator, OrientationGateLetsAFastTurnThroughAndGrowsWithTheGap) {
  // 1000 °/s and 10° of margin: 19.9° in 10 ms passes, 20.1° does not; 60° passes 50 ms after
  // the last accepted pose, as the position gate grows.
  const double deg = M_PI / 180.0;
  {
    StateEstimator est = settled();
    EXPECT_EQ(est.addPose(0.51, Eigen::Vector3d(0.2, -0.1, 0.8), yawed(19.9 * deg)),
              PoseCheck::kAccepted);
  }
  StateEstimator est = settled();
  const Eigen::Vector3d p(0.2, -0.1, 0.8);
  EXPECT_EQ(est.addPose(0.51, p, yawed(20.1 * deg)), PoseCheck::kOrientationJump);
  for (int k = 1; k <= 4; ++k) {
    EXPECT_EQ(est.addPose(0.5 + k * kDt, p, yawed(60.0 * deg)), PoseCheck::kOrientationJump) << k;
  }
  EXPECT_EQ(est.addPose(0.55, p, yawed(60.0 * deg)), PoseCheck::kAccepted);
  EXPECT_NEAR(est.predict(0.55).yaw_rad, 60.0 * deg, 1e-9);
  // q and −q are one rotation.
  Eigen::Quaterniond same = yawed(60.0 * deg);
  same.coeffs() *= -1.0;
  EXPECT_EQ(est.addPose(0.56, p, same), PoseCheck::kAccepted);
}

// ---------------------------------------------------------------------------------------------
// Coasting through gaps on the model.
// ---------------------------------------------------------------------------------------------

/// params() with the shipped gap handling: the filter restarts only after 1 s.
StateEstimatorParams coasting() {
  StateEstimatorParams p = params();
  p.max_gap_s = 1.0;
  p.coast_after_s = 0.1;
  p.coast_acceleration_error_mps2 = 2.0;
  return p;
}

TEST(StateEstimator, ModelInputsChangeNothingWhilePosesKeepComing) {
  // GIVEN two estimators fed the same poses every 10 ms (gaps below coast_after_s), one also
  // given model inputs, THEN their states are bit-identical, never coasting, with no margin.
  StateEstimator plain(params());
  StateEstimator with_model(params());
  std::mt19937_64 rng(7);
  std::normal_distribution<double> noise(0.0, 0.001);
  for (int k = 0; k <= 200; ++k) {
    const double t = k * kDt;
    const Eigen::Vector3d p(0.3 * t, std::sin(t), 0.8 + noise(rng));
    ASSERT_EQ(plain.addPose(t, p, kLevel), PoseCheck::kAccepted);
    ASSERT_EQ(with_model.addPose(t, p, kLevel), PoseCheck::kAccepted);
    with_model.addModelInput(t, VehicleModelInput{Eigen::Vector3d(3.0, -2.0, 1.0), 0.4, 0.0});
    for (double ahead : {0.0, 0.01, 0.09}) {
      const VehicleState a = plain.predict(t + ahead);
      const VehicleState b = with_model.predict(t + ahead);
      ASSERT_EQ(a.position_m, b.position_m);
      ASSERT_EQ(a.velocity_mps, b.velocity_mps);
      ASSERT_EQ(a.tilt_rad, b.tilt_rad);
      ASSERT_FALSE(b.coasting);
      ASSERT_EQ(b.barrier_margin_m, 0.0);
    }
  }
}

TEST(StateEstimator, BeyondCoastAfterThePredictionFollowsTheModel) {
  // GIVEN a vehicle hovering at rest, WHEN the poses stop at t = 0.5 and the model says it
  // accelerates at (1, 0, −0.5) m/s² with a 0.2 rad tilt from t = 0.55, THEN the prediction at
  // 0.5 + τ is at rest until coast_after_s (0.1 s) and then carried by that acceleration from
  // 0.6 on; the state coasts, with margin ½·2·(τ − 0.1)² and the model's tilt.
  StateEstimator est(coasting());
  const Eigen::Vector3d p0(0.2, -0.1, 0.8);
  for (int k = 0; k <= 50; ++k) ASSERT_EQ(est.addPose(k * kDt, p0, kLevel), PoseCheck::kAccepted);
  const Eigen::Vector3d a(1.0, 0.0, -0.5);
  for (int k = 55; k <= 150; ++k) est.addModelInput(k * kDt, VehicleModelInput{a, 0.2, 0.0});
  const VehicleState early = est.predict(0.6);
  EXPECT_FALSE(early.coasting);
  EXPECT_EQ(early.barrier_margin_m, 0.0);
  EXPECT_LT((early.position_m - p0).norm(), 1e-6);
  for (double tau : {0.2, 0.5, 0.9}) {
    const VehicleState s = est.predict(0.5 + tau);
    const double coast = tau - 0.1;
    EXPECT_TRUE(s.coasting) << tau;
    EXPECT_NEAR(s.barrier_margin_m, 0.5 * 2.0 * coast * coast, 1e-12) << tau;
    EXPECT_NEAR(est.coastMarginM(tau), s.barrier_margin_m, 1e-15);
    EXPECT_LT((s.position_m - (p0 + 0.5 * a * coast * coast)).norm(), 1e-6) << tau;
    EXPECT_LT((s.velocity_mps - a * coast).norm(), 1e-6) << tau;
    EXPECT_EQ(s.tilt_rad, 0.2);
  }
}

TEST(StateEstimator, CoastingYawFollowsTheModelsYawRate) {
  // The vehicle was yawing at 1 rad/s (the model's yaw rate since before the gap): coasting, the
  // yaw turns on from the last pose's; before coast_after_s it is the last pose's.
  StateEstimator est(coasting());
  for (int k = 0; k <= 50; ++k) {
    ASSERT_EQ(est.addPose(k * kDt, Eigen::Vector3d(0.2, -0.1, 0.8), yawed(0.02 * k)),
              PoseCheck::kAccepted);
  }
  for (int k = 50; k <= 150; ++k) {
    est.addModelInput(k * kDt, VehicleModelInput{Eigen::Vector3d::Zero(), 0.0, 1.0});
  }
  EXPECT_NEAR(est.predict(0.55).yaw_rad, 1.0, 1e-9);
  for (double tau : {0.2, 0.5, 0.9}) {
    EXPECT_NEAR(est.predict(0.5 + tau).yaw_rad, 1.0 + tau, 1e-9) << tau;
  }
  // Wrapped to (−π, π].
  for (int k = 151; k <= 300; ++k) {
    est.addModelInput(k * kDt, VehicleModelInput{Eigen::Vector3d::Zero(), 0.0, 20.0});
  }
  // 1 rad/s from 0.5 until the first 20 rad/s input at 1.51, then 20 rad/s until 1.9.
  const double yaw = est.predict(1.9).yaw_rad;
  EXPECT_LE(std::fabs(yaw), M_PI);
  EXPECT_NEAR(std::remainder(yaw - (1.0 + 1.01 + 20.0 * 0.39), 2.0 * M_PI), 0.0, 1e-9);
}

TEST(StateEstimator, AGapShorterThanMaxGapKeepsTheVelocity) {
  // GIVEN a vehicle flying at 1 m/s along x, WHEN 0.9 s of poses are missing and the model says
  // it kept its velocity, THEN the first pose after the gap is fused (no restart: still
  // initialised) and the velocity is still 1 m/s, at once and ten poses later.
  StateEstimator est(coasting());
  const Eigen::Vector3d v(1.0, 0.0, 0.0);
  feedConstantVelocity(&est, Eigen::Vector3d(0.0, 0.0, 0.8), v, 0.5, 0.0, nullptr);
  for (int k = 50; k <= 140; ++k)
    est.addModelInput(k * kDt, VehicleModelInput{Eigen::Vector3d::Zero(), 0.0, 0.0});
  for (int k = 140; k <= 150; ++k) {
    const double t = k * kDt;
    ASSERT_EQ(est.addPose(t, Eigen::Vector3d(t, 0.0, 0.8), kLevel), PoseCheck::kAccepted) << k;
    EXPECT_TRUE(est.initialized());
    EXPECT_LT((est.predict(t).velocity_mps - v).norm(), 1e-3) << k;
  }
}

TEST(StateEstimator, TheFirstPoseAfterAGapIsFusedAgainstTheCoast) {
  // GIVEN a vehicle at 1 m/s that brakes at 2 m/s² to rest during a 0.6 s gap, as the model
  // says, WHEN the poses come back where it stopped, THEN the estimate is at rest there at once
  // (the innovation is small against the coast), not carried on at 1 m/s.
  StateEstimator est(coasting());
  const Eigen::Vector3d v(1.0, 0.0, 0.0);
  feedConstantVelocity(&est, Eigen::Vector3d(0.0, 0.0, 0.8), v, 0.5, 0.0, nullptr);
  // Braking from 0.6 (coast_after_s after the last pose) to 1.1, then at rest.
  for (int k = 60; k <= 110; ++k)
    est.addModelInput(k * kDt, VehicleModelInput{Eigen::Vector3d(-2.0, 0.0, 0.0), 0.2, 0.0});
  est.addModelInput(1.1, VehicleModelInput{Eigen::Vector3d::Zero(), 0.0, 0.0});
  // Truth: 1 m/s until 0.6, then braking 0.5 s: x = 0.6 + 0.25.
  const Eigen::Vector3d stop(0.85, 0.0, 0.8);
  const VehicleState coast = est.predict(1.1);
  EXPECT_LT((coast.position_m - stop).norm(), 1e-6);
  EXPECT_LT(coast.velocity_mps.norm(), 1e-6);
  ASSERT_EQ(est.addPose(1.1, stop, kLevel), PoseCheck::kAccepted);
  EXPECT_TRUE(est.initialized());
  EXPECT_LT(est.predict(1.1).velocity_mps.norm(), 1e-3);
  EXPECT_LT((est.predict(1.1).position_m - stop).norm(), 1e-6);
}

TEST(StateEstimator, ModelInputRing) {
  StateEstimator est(coasting());
  est.addModelInput(1.0, VehicleModelInput{Eigen::Vector3d(1.0, 0.0, 0.0), 0.1, 0.0});
  est.addModelInput(
      0.5, VehicleModelInput{Eigen::Vector3d(9.0, 0.0, 0.0), 0.1, 0.0});  // earlier: ignored
  est.addModelInput(
      2.0, VehicleModelInput{Eigen::Vector3d(kNan, 0.0, 0.0), 0.1, 0.0});  // non-finite: ignored
  est.addModelInput(kInf, VehicleModelInput{Eigen::Vector3d::Zero(), 0.1, 0.0});
  EXPECT_EQ(est.modelInputs(), 1);
  est.addModelInput(
      1.0, VehicleModelInput{Eigen::Vector3d(2.0, 0.0, 0.0), 0.1, 0.0});  // the same time: replaces
  EXPECT_EQ(est.modelInputs(), 1);
  for (int k = 1; k < 2 * StateEstimator::kModelInputCapacity; ++k) {
    est.addModelInput(1.0 + k * 1e-3, VehicleModelInput{Eigen::Vector3d::Zero(), 0.0, 0.0});
  }
  EXPECT_EQ(est.modelInputs(), StateEstimator::kModelInputCapacity);
  // A pose drops every input that ended before it (all but the one acting at its stamp).
  ASSERT_EQ(est.addPose(2.5, Eigen::Vector3d::Zero(), kLevel), PoseCheck::kAccepted);
  EXPECT_EQ(est.modelInputs(), 1 + static_cast<int>(std::lround((3.047 - 2.5) / 1e-3)));
  est.reset();
  EXPECT_EQ(est.modelInputs(), 0);
}

TEST(StateEstimator, ResetForgetsEverything) {
  StateEstimator est = settled();
  EXPECT_EQ(est.addPose(0.51, Eigen::Vector3d(5.0, 0.0, 0.0), kLevel), PoseCheck::kJump);
  est.reset();
  EXPECT_FALSE(est.initialized());
  EXPECT_EQ(est.consecutiveRejections(), 0);
  EXPECT_EQ(est.ageS(1.0), kInf);
  // Any stamp and any position are accepted as the first pose after a reset.
  EXPECT_EQ(est.addPose(0.1, Eigen::Vector3d(5.0, 0.0, 0.0), kLevel), PoseCheck::kAccepted);
  EXPECT_EQ(est.predict(0.1).position_m, Eigen::Vector3d(5.0, 0.0, 0.0));
}

TEST(StateEstimator, PoseCheckNames) {
  const PoseCheck all[] = {PoseCheck::kAccepted, PoseCheck::kNonFinite, PoseCheck::kBadQuaternion,
                           PoseCheck::kNotNewer, PoseCheck::kJump,      PoseCheck::kAheadOfClock};
  std::vector<std::string> names;
  for (PoseCheck c : all) {
    const std::string name = toString(c);
    EXPECT_FALSE(name.empty());
    for (const std::string& other : names) EXPECT_NE(name, other);
    names.push_back(name);
  }
}

// ---------------------------------------------------------------------------------------------
// Orientation.
// ---------------------------------------------------------------------------------------------

/// params() without the orientation gate (any rotation between two poses is accepted).
StateEstimatorParams ungatedOrientation() {
  StateEstimatorParams p = params();
  p.rotation_jump_margin_rad = M_PI;
  return p;
}

TEST(StateEstimator, YawAndTiltFromZxyEulerAngles) {
  std::mt19937_64 rng(42);
  std::uniform_real_distribution<double> tilt_angle(-1.3, 1.3);  // |φ|, |θ| < 75°
  std::uniform_real_distribution<double> yaw_angle(-M_PI, M_PI);
  StateEstimator est(ungatedOrientation());
  double t = 0.0;
  for (int i = 0; i < 500; ++i) {
    const double roll = tilt_angle(rng);
    const double pitch = tilt_angle(rng);
    const double yaw = yaw_angle(rng);
    Eigen::Quaterniond q(rotationZxy(roll, pitch, yaw));
    if (i % 2 == 1) q.coeffs() *= 1.04;  // slightly off unit norm: normalised, not rejected
    t += kDt;
    ASSERT_EQ(est.addPose(t, Eigen::Vector3d(0.0, 0.0, 0.8), q), PoseCheck::kAccepted);
    const VehicleState s = est.predict(t);
    EXPECT_NEAR(wrapAngle(s.yaw_rad - yaw), 0.0, 1e-9) << "roll " << roll << " pitch " << pitch;
    // R·e₃ of eq. (1) has z component cos φ cos θ.
    EXPECT_NEAR(s.tilt_rad, std::acos(std::cos(roll) * std::cos(pitch)), 1e-9);
  }
}

TEST(StateEstimator, TiltOfSimpleRotations) {
  StateEstimator est(ungatedOrientation());
  const Eigen::Vector3d p(0.0, 0.0, 0.8);
  ASSERT_EQ(
      est.addPose(0.0, p, Eigen::Quaterniond(Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitX()))),
      PoseCheck::kAccepted);
  EXPECT_NEAR(est.predict(0.0).tilt_rad, 0.3, 1e-12);
  EXPECT_NEAR(est.predict(0.0).yaw_rad, 0.0, 1e-12);
  ASSERT_EQ(
      est.addPose(0.01, p, Eigen::Quaterniond(Eigen::AngleAxisd(1.0, Eigen::Vector3d::UnitZ()))),
      PoseCheck::kAccepted);
  EXPECT_NEAR(est.predict(0.01).tilt_rad, 0.0, 1e-12);
  EXPECT_NEAR(est.predict(0.01).yaw_rad, 1.0, 1e-12);
  ASSERT_EQ(
      est.addPose(0.02, p, Eigen::Quaterniond(Eigen::AngleAxisd(-0.4, Eigen::Vector3d::UnitY()))),
      PoseCheck::kAccepted);
  EXPECT_NEAR(est.predict(0.02).tilt_rad, 0.4, 1e-12);
}

// ---------------------------------------------------------------------------------------------
// Parameters.
// ---------------------------------------------------------------------------------------------

bool hasError(const std::vector<std::string>& errors, const std::string& key) {
  for (const std::string& e : errors) {
    if (e.rfind(key + ":", 0) == 0) return true;
  }
  return false;
}

TEST(StateEstimatorParams, ValidParamsHaveNoErrors) { EXPECT_TRUE(params().validate().empty()); }

TEST(StateEstimatorParams, ZeroStructIsRejected) {
  const std::vector<std::string> errors = StateEstimatorParams{}.validate();
  for (const char* key : {"position_noise_m", "acceleration_noise_mps2", "max_speed_mps",
                          "max_gap_s", "max_rotation_rate_dps", "coast_after_s"}) {
    EXPECT_TRUE(hasError(errors, key)) << key;
  }
  EXPECT_FALSE(hasError(errors, "jump_margin_m"));             // 0 is a valid margin
  EXPECT_FALSE(hasError(errors, "rotation_jump_margin_deg"));  // so is this one
  EXPECT_EQ(errors.size(), 6u);
}

TEST(StateEstimatorParams, EveryBadFieldIsListed) {
  StateEstimatorParams p;
  p.position_noise_m = -0.001;
  p.acceleration_noise_mps2 = kNan;
  p.max_speed_mps = kInf;
  p.jump_margin_m = -0.1;
  p.max_gap_s = 0.0;
  p.max_rotation_rate_radps = kNan;
  p.rotation_jump_margin_rad = -1.0;
  p.coast_after_s = kInf;
  p.coast_acceleration_error_mps2 = -1.0;
  const std::vector<std::string> errors = p.validate();
  EXPECT_EQ(errors.size(), 9u);
  for (const char* key :
       {"position_noise_m", "acceleration_noise_mps2", "max_speed_mps", "jump_margin_m",
        "max_gap_s", "max_rotation_rate_dps", "rotation_jump_margin_deg", "coast_after_s",
        "coast_acceleration_error_mps2"}) {
    EXPECT_TRUE(hasError(errors, key)) << key;
  }
}

TEST(StateEstimatorParams, EachBadFieldAlone) {
  struct Case {
    const char* key;
    double StateEstimatorParams::*field;
    std::vector<double> bad;
  };
  const Case cases[] = {
      {"position_noise_m",
       &StateEstimatorParams::position_noise_m,
       {0.0, -1.0, kNan, kInf, 0.11, 1e300}},
      {"acceleration_noise_mps2",
       &StateEstimatorParams::acceleration_noise_mps2,
       {0.0, -1.0, kNan, kInf, 101.0, 1e300}},
      {"vertical_acceleration_noise_mps2",
       &StateEstimatorParams::vertical_acceleration_noise_mps2,
       {-1.0, kNan, kInf, 101.0, 1e300}},
      {"max_speed_mps", &StateEstimatorParams::max_speed_mps, {0.0, -1.0, kNan, kInf, 20.5, 1e300}},
      {"jump_margin_m", &StateEstimatorParams::jump_margin_m, {-1e-3, kNan, kInf, 1.5}},
      {"max_gap_s", &StateEstimatorParams::max_gap_s, {0.0, -0.1, kNan, kInf, 1.5}},
      {"max_stamp_lead_s", &StateEstimatorParams::max_stamp_lead_s, {-1e-3, 0.1, 0.51, kNan, kInf}},
      {"max_rotation_rate_dps",
       &StateEstimatorParams::max_rotation_rate_radps,
       {0.0, -1.0, kNan, kInf, 88.0}},
      {"rotation_jump_margin_deg",
       &StateEstimatorParams::rotation_jump_margin_rad,
       {-1e-3, 3.2, kNan, kInf}},
      // Above max_gap_s (0.1): the coast would never be fused.
      {"coast_after_s", &StateEstimatorParams::coast_after_s, {0.0, -0.1, 0.11, kNan, kInf}},
      {"coast_acceleration_error_mps2",
       &StateEstimatorParams::coast_acceleration_error_mps2,
       {-1e-3, 20.5, kNan, kInf}},
  };
  for (const Case& c : cases) {
    for (double v : c.bad) {
      StateEstimatorParams p = params();
      p.*c.field = v;
      const std::vector<std::string> errors = p.validate();
      ASSERT_EQ(errors.size(), 1u) << c.key << " = " << v;
      EXPECT_TRUE(hasError(errors, c.key)) << c.key << " = " << v << ": " << errors[0];
    }
  }
}

}  // namespace
}  // namespace cbf_teleop
