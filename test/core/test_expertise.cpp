// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
// ExpertiseAccumulator: eq. (21), expertise = ∫ ‖û − u‖² dt / (t₂ − t₁), zero-order hold.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "cbf_teleop/core/expertise.h"

namespace cbf_teleop {
namespace {

constexpr double kNan = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

/// One sample of the trace: the pilot's command, the rectified command and û − u.
struct Sample {
  double t_s;
  AttitudeThrust pilot;
  AttitudeThrust rectified;
  Eigen::Vector3d u_mps2;
  Eigen::Vector3d u_hat_mps2;
};

bool add(ExpertiseAccumulator* acc, const Sample& s) {
  return acc->add(s.t_s, s.pilot, s.rectified, s.u_mps2, s.u_hat_mps2);
}

/// The hand-made trace, with non-uniform steps Δt = 0.1, 0.2, 0.3 s:
///
///   k  t_k   Δroll  Δpitch  Δthrust  û − u       ‖û − u‖²
///   0  0.0   0.1    −0.2    0.05     (1, 2, 2)   9
///   1  0.1   0.2     0.0    0.05     (0, 0, 0)   0
///   2  0.3   0.0     0.1    0.05     (3, 0, 4)   25
///   3  0.6   0.5     0.7    9.0      (7, 7, 7)   147   (ends the interval, never integrated)
///
/// Zero-order hold: sample k counts from t_k to t_{k+1}; t₁ = 0, t₂ = 0.6.
///   roll:   (0.01·0.1 + 0.04·0.2 + 0·0.3) / 0.6    = 0.009 / 0.6  = 0.015
///   pitch:  (0.04·0.1 + 0·0.2 + 0.01·0.3) / 0.6    = 0.007 / 0.6  = 0.0116666…
///   thrust: 0.0025·(0.1 + 0.2 + 0.3) / 0.6         = 0.0025
///   accel:  (9·0.1 + 0·0.2 + 25·0.3) / 0.6         = 8.4 / 0.6    = 14
std::vector<Sample> handTrace() {
  // The pilot values are arbitrary (only the differences matter); they are not round so that a
  // mix-up between pilot and rectified would show.
  const AttitudeThrust p{0.03, -0.07, 0.31};
  const Eigen::Vector3d u(0.4, -1.1, 0.25);
  auto rect = [&](double dr, double dp, double df) {
    return AttitudeThrust{p.roll_rad + dr, p.pitch_rad + dp, p.thrust_n + df};
  };
  return {
      {0.0, p, rect(0.1, -0.2, 0.05), u, u + Eigen::Vector3d(1.0, 2.0, 2.0)},
      {0.1, p, rect(0.2, 0.0, 0.05), u, u},
      {0.3, p, rect(0.0, 0.1, 0.05), u, u + Eigen::Vector3d(3.0, 0.0, 4.0)},
      {0.6, p, rect(0.5, 0.7, 9.0), u, u + Eigen::Vector3d(7.0, 7.0, 7.0)},
  };
}

constexpr double kTol = 1e-12;

/// What the whole hand trace integrates to.
void expectWholeHandTrace(const Expertise& e) {
  EXPECT_NEAR(e.duration_s, 0.6, kTol);
  EXPECT_NEAR(e.roll_rad2, 0.015, kTol);
  EXPECT_NEAR(e.pitch_rad2, 0.007 / 0.6, kTol);
  EXPECT_NEAR(e.thrust_n2, 0.0025, kTol);
  EXPECT_NEAR(e.acceleration_m2ps4, 14.0, 1e-10);
}

/// e's four scores, exactly where they are zero (nothing may leak into a channel).
void expectScores(const Expertise& e, double roll_rad2, double pitch_rad2, double thrust_n2,
                  double acceleration_m2ps4) {
  const auto expect = [](double actual, double expected, const char* name) {
    if (expected == 0.0) {
      EXPECT_EQ(actual, 0.0) << name;
    } else {
      EXPECT_NEAR(actual, expected, kTol) << name;
    }
  };
  expect(e.roll_rad2, roll_rad2, "roll_rad2");
  expect(e.pitch_rad2, pitch_rad2, "pitch_rad2");
  expect(e.thrust_n2, thrust_n2, "thrust_n2");
  expect(e.acceleration_m2ps4, acceleration_m2ps4, "acceleration_m2ps4");
}

TEST(Expertise, HandComputedTraceWithNonUniformSteps) {
  ExpertiseAccumulator acc;
  for (const Sample& s : handTrace()) ASSERT_TRUE(add(&acc, s));
  expectWholeHandTrace(acc.value());
}

TEST(Expertise, PartialTraceGivesTheRunningValue) {
  // After the first three samples: t₂ = 0.3, ∫roll = 0.009, ∫accel = 0.9 (sample 2 not yet
  // integrated).
  ExpertiseAccumulator acc;
  const std::vector<Sample> trace = handTrace();
  for (int k = 0; k < 3; ++k) ASSERT_TRUE(add(&acc, trace[k]));
  const Expertise e = acc.value();
  EXPECT_NEAR(e.duration_s, 0.3, kTol);
  EXPECT_NEAR(e.roll_rad2, 0.009 / 0.3, kTol);
  EXPECT_NEAR(e.pitch_rad2, 0.004 / 0.3, kTol);
  EXPECT_NEAR(e.thrust_n2, 0.0025, kTol);
  EXPECT_NEAR(e.acceleration_m2ps4, 0.9 / 0.3, 1e-10);
}

TEST(Expertise, ZeroBeforeTwoSamples) {
  ExpertiseAccumulator acc;
  Expertise e = acc.value();
  EXPECT_EQ(e.duration_s, 0.0);
  EXPECT_EQ(e.roll_rad2, 0.0);
  EXPECT_EQ(e.acceleration_m2ps4, 0.0);

  ASSERT_TRUE(add(&acc, handTrace()[0]));
  e = acc.value();
  EXPECT_EQ(e.duration_s, 0.0);
  expectScores(e, 0.0, 0.0, 0.0, 0.0);
}

TEST(Expertise, IdenticalPilotAndRectifiedScoresZero) {
  ExpertiseAccumulator acc;
  double t = 2.5;
  for (int k = 0; k < 50; ++k) {
    const AttitudeThrust c{0.01 * k, -0.02 * k, 0.3 + 0.001 * k};
    const Eigen::Vector3d u(0.1 * k, -0.3, 0.05 * k);
    ASSERT_TRUE(acc.add(t, c, c, u, u));
    t += 0.01 + 0.001 * (k % 3);  // non-uniform steps
  }
  const Expertise e = acc.value();
  EXPECT_GT(e.duration_s, 0.5);
  expectScores(e, 0.0, 0.0, 0.0, 0.0);
}

TEST(Expertise, ChannelsAreIndependent) {
  // A difference in one channel only shows in that channel.
  const AttitudeThrust p{0.1, 0.2, 0.3};
  const Eigen::Vector3d u(1.0, 2.0, 3.0);
  // The pilot's p and u from t = 0 to `t1_s`, rectified to `rectified` and `u_hat` at t = 0.
  const auto scores = [&](const AttitudeThrust& rectified, const Eigen::Vector3d& u_hat,
                          double t1_s) {
    ExpertiseAccumulator acc;
    EXPECT_TRUE(acc.add(0.0, p, rectified, u, u_hat));
    EXPECT_TRUE(acc.add(t1_s, p, p, u, u));
    return acc.value();
  };
  expectScores(scores(AttitudeThrust{0.4, 0.2, 0.3}, u, 1.0), 0.09, 0.0, 0.0, 0.0);
  expectScores(scores(AttitudeThrust{0.1, -0.3, 0.3}, u, 2.0), 0.0, 0.25, 0.0, 0.0);
  expectScores(scores(AttitudeThrust{0.1, 0.2, 0.1}, u, 0.5), 0.0, 0.0, 0.04, 0.0);
  expectScores(scores(p, u + Eigen::Vector3d(0.0, -2.0, 0.0), 0.25), 0.0, 0.0, 0.0, 4.0);
}

TEST(Expertise, IgnoresNonIncreasingStamps) {
  ExpertiseAccumulator acc;
  const std::vector<Sample> trace = handTrace();
  ASSERT_TRUE(add(&acc, trace[0]));
  ASSERT_TRUE(add(&acc, trace[1]));
  // A duplicate of t = 0.1 and an older t = 0.05, with large differences that would show.
  Sample dup = trace[3];
  dup.t_s = 0.1;
  EXPECT_FALSE(add(&acc, dup));
  dup.t_s = 0.05;
  EXPECT_FALSE(add(&acc, dup));
  ASSERT_TRUE(add(&acc, trace[2]));
  ASSERT_TRUE(add(&acc, trace[3]));
  expectWholeHandTrace(acc.value());
}

TEST(Expertise, IgnoresNonFiniteSamples) {
  const std::vector<Sample> trace = handTrace();
  std::vector<Sample> bad;
  for (double v : {kNan, kInf, -kInf}) {
    Sample s = trace[3];
    s.t_s = 0.2;  // between samples 1 and 2, so a wrongly accepted one changes the integral
    for (int field = 0; field < 13; ++field) {
      Sample b = s;
      double* const fields[13] = {&b.t_s,
                                  &b.pilot.roll_rad,
                                  &b.pilot.pitch_rad,
                                  &b.pilot.thrust_n,
                                  &b.rectified.roll_rad,
                                  &b.rectified.pitch_rad,
                                  &b.rectified.thrust_n,
                                  &b.u_mps2.x(),
                                  &b.u_hat_mps2.x(),
                                  &b.u_mps2.y(),
                                  &b.u_hat_mps2.y(),
                                  &b.u_mps2.z(),
                                  &b.u_hat_mps2.z()};
      *fields[field] = v;
      bad.push_back(b);
    }
  }
  for (size_t i = 0; i < bad.size(); ++i) {
    SCOPED_TRACE("bad sample " + std::to_string(i));
    ExpertiseAccumulator acc;
    ASSERT_TRUE(add(&acc, trace[0]));
    ASSERT_TRUE(add(&acc, trace[1]));
    EXPECT_FALSE(add(&acc, bad[i]));
    ASSERT_TRUE(add(&acc, trace[2]));
    ASSERT_TRUE(add(&acc, trace[3]));
    expectWholeHandTrace(acc.value());
  }
}

TEST(Expertise, NonFiniteFirstSampleDoesNotStartTheInterval) {
  ExpertiseAccumulator acc;
  Sample s = handTrace()[0];
  s.t_s = -5.0;
  s.u_hat_mps2.x() = kNan;
  EXPECT_FALSE(add(&acc, s));
  for (const Sample& k : handTrace()) ASSERT_TRUE(add(&acc, k));
  EXPECT_NEAR(acc.value().duration_s, 0.6, kTol);
  EXPECT_NEAR(acc.value().roll_rad2, 0.015, kTol);
}

TEST(Expertise, ResetStartsOver) {
  ExpertiseAccumulator acc;
  for (const Sample& s : handTrace()) ASSERT_TRUE(add(&acc, s));
  acc.reset();
  EXPECT_EQ(acc.value().duration_s, 0.0);
  EXPECT_EQ(acc.value().roll_rad2, 0.0);
  // Earlier stamps are accepted after a reset, and the old integral is gone.
  const AttitudeThrust p{0.0, 0.0, 0.3};
  const AttitudeThrust r{0.0, 0.0, 0.5};
  const Eigen::Vector3d u = Eigen::Vector3d::Zero();
  ASSERT_TRUE(acc.add(-1.0, p, r, u, u));
  ASSERT_TRUE(acc.add(-0.5, p, p, u, u));
  const Expertise e = acc.value();
  EXPECT_NEAR(e.duration_s, 0.5, kTol);
  expectScores(e, 0.0, 0.0, 0.04, 0.0);
}

}  // namespace
}  // namespace cbf_teleop
