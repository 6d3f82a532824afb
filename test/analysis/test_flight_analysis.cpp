// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
// FlightAnalyzer: a flight's rows summed up (closest approach, time in violation, overrides and
// eq. (21) across several flights), on hand-made traces whose answers are worked out by hand.
#include <gtest/gtest.h>

#include <Eigen/Core>

#include <limits>

#include "cbf_teleop/analysis/flight_analysis.h"

namespace cbf_teleop {
namespace {

/// A hand-made trace: rows at chosen times with chosen pilot and rectified values.
ReplayRow handRow(double t, FlightMode mode, bool just_armed, double d_roll, double d_thrust,
                  const Eigen::Vector3d& d_u, double h) {
  ReplayRow row;
  row.stamp_s = 100.0 + t;
  row.mode = mode;
  row.just_armed = just_armed;
  row.rectified = mode == FlightMode::kArmed;
  row.result.pilot = AttitudeThrust{0.05, 0.0, 0.3};
  row.result.rectified = AttitudeThrust{0.05 + d_roll, 0.0, 0.3 + d_thrust};
  row.result.u_mps2 = Eigen::Vector3d(0.5, 0.0, 0.0);
  row.result.u_hat_mps2 = row.result.u_mps2 + d_u;
  row.result.overridden = d_roll != 0.0 || d_thrust != 0.0;
  row.h = {h};
  return row;
}

TEST(FlightAnalyzerTest, ExpertiseAndViolationTimeOfAHandMadeTraceAreTheHandValues) {
  FlightAnalyzer a({"wall"}, {});
  const double nan = std::numeric_limits<double>::quiet_NaN();
  a.add(handRow(0.00, FlightMode::kDisarmed, false, 0, 0, Eigen::Vector3d::Zero(), nan));
  a.add(handRow(0.01, FlightMode::kArmed, true, 0.1, 0.05, Eigen::Vector3d(1, 0, 0), 0.1));
  a.add(handRow(0.03, FlightMode::kArmed, false, 0.2, 0.0, Eigen::Vector3d(0, 2, 0), -0.05));
  a.add(handRow(0.04, FlightMode::kArmed, false, 0.0, 0.0, Eigen::Vector3d::Zero(), 0.2));
  a.add(handRow(0.06, FlightMode::kDisarmed, false, 0, 0, Eigen::Vector3d::Zero(), -0.5));
  const ReplaySummary s = a.summary();
  // eq. (21), zero-order hold from t₁ = 0.01 to t₂ = 0.04 s:
  //   roll:  (0.1² · 0.02 + 0.2² · 0.01) / 0.03 = 0.0006 / 0.03 = 0.02 rad²
  //   thrust: 0.05² · 0.02 / 0.03 = 1/600 N², acceleration: (1 · 0.02 + 4 · 0.01) / 0.03 = 2.
  EXPECT_NEAR(s.expertise.duration_s, 0.03, 1e-12);
  EXPECT_NEAR(s.expertise.roll_rad2, 0.02, 1e-12);
  EXPECT_NEAR(s.expertise.pitch_rad2, 0.0, 1e-15);
  EXPECT_NEAR(s.expertise.thrust_n2, 1.0 / 600.0, 1e-12);
  EXPECT_NEAR(s.expertise.acceleration_m2ps4, 2.0, 1e-12);
  // ARMED from 0.01 to 0.06 s; h < 0 from 0.03 to 0.04 s; the disarmed −0.5 does not count.
  EXPECT_NEAR(s.armed_s, 0.05, 1e-12);
  EXPECT_NEAR(s.duration_s, 0.06, 1e-12);
  ASSERT_EQ(s.constraints.size(), 1u);
  EXPECT_TRUE(s.constraints[0].engaged);
  EXPECT_DOUBLE_EQ(s.constraints[0].min_h, -0.05);
  EXPECT_NEAR(s.constraints[0].min_h_t_s, 0.03, 1e-12);
  EXPECT_NEAR(s.constraints[0].time_in_violation_s, 0.01, 1e-12);
  EXPECT_DOUBLE_EQ(s.deepest_violation, 0.05);
  EXPECT_EQ(s.rectified_ticks, 3);
  EXPECT_EQ(s.overridden_ticks, 2);
  EXPECT_EQ(s.flights, 1);

  // A second flight: 0.5 rad of roll for 0.1 s. Combined: (0.0006 + 0.25 · 0.1) / 0.13.
  a.add(handRow(1.00, FlightMode::kArmed, true, 0.5, 0.0, Eigen::Vector3d::Zero(), 0.1));
  a.add(handRow(1.10, FlightMode::kArmed, false, 0.0, 0.0, Eigen::Vector3d::Zero(), 0.1));
  const ReplaySummary two = a.summary();
  EXPECT_EQ(two.flights, 2);
  EXPECT_NEAR(two.expertise.duration_s, 0.13, 1e-12);
  EXPECT_NEAR(two.expertise.roll_rad2, (0.0006 + 0.025) / 0.13, 1e-12);
}

}  // namespace
}  // namespace cbf_teleop
