// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
#include "cbf_teleop/analysis/vehicle_identification.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "cbf_teleop/core/attitude_map.h"
#include "cbf_teleop/sim/quadrotor_sim.h"
#include "identification_flight.h"

namespace cbf_teleop {
namespace {

using test::attitudeScript;
using test::flySim;
using test::kConfiguredMass_kg;
using test::kDeg;
using test::SimFlight;
using test::simRiseTime63;

IdentificationParams params() { return test::identificationParams(); }

TEST(IdentificationParams, DefaultsNeedTheVehicle) {
  EXPECT_FALSE(IdentificationParams{}.validate().empty());
  EXPECT_TRUE(params().validate().empty());
  IdentificationParams p = params();
  p.max_time_constant_s = 0.001;
  ASSERT_EQ(p.validate().size(), 1u);
  EXPECT_EQ(p.validate()[0], "max_time_constant_s: must be > 0.005");
}

// An exactly first-order attitude with a known τ and offsets: recovered to 1 %.
TEST(IdentifyAttitude, RecoversAKnownFirstOrderLagAndOffset) {
  const double tau = 0.12;
  const Eigen::Vector2d offset(1.0 * kDeg, -0.5 * kDeg);
  std::vector<TimedCommand> commands;
  std::vector<TimedPose> poses;
  Eigen::Vector2d x = offset;
  CrazyflieCommand held;
  for (int k = 0; k < 1000; ++k) {
    const double t_cmd = 0.003 + 0.01 * k;  // commands 3 ms after each pose
    const double t_pose = 0.01 * k;
    // Exact first-order propagation over [t_pose, t_pose + 0.01] with the held command.
    TimedPose pose;
    pose.t_s = t_pose;
    pose.orientation = Eigen::Quaterniond(rotationZxy(x.x(), x.y(), 0.3));
    pose.position_m = Eigen::Vector3d(0.0, 0.0, 1.0);
    poses.push_back(pose);
    CrazyflieCommand c = attitudeScript(4.0 + 0.01 * k);
    c.thrust_pwm = 40000.0;
    commands.push_back(TimedCommand{t_cmd, c});
    const Eigen::Vector2d u_old(held.roll_rad, held.pitch_rad);
    const Eigen::Vector2d u_new(c.roll_rad, c.pitch_rad);
    if (k == 0) x = u_new + offset;  // start at rest under the first command
    x = (u_old + offset) + (x - u_old - offset) * std::exp(-0.003 / tau);
    x = (u_new + offset) + (x - u_new - offset) * std::exp(-0.007 / tau);
    held = c;
  }
  const AttitudeFit fit = identifyAttitude(poses, commands, params());
  ASSERT_TRUE(fit.ok) << fit.message;
  EXPECT_NEAR(fit.time_constant_s, tau, 0.01 * tau);
  EXPECT_NEAR(fit.roll_offset_rad, offset.x(), 0.02 * kDeg);
  EXPECT_NEAR(fit.pitch_offset_rad, offset.y(), 0.02 * kDeg);
  EXPECT_LT(fit.rms_error_rad, 0.01 * kDeg);
}

// A vehicle 15 % heavier than configured (battery, guards, markers), flown in QuadrotorSim: the
// hover fit recovers its mass within 3 % and the attitude fit a τ near the simulator's own
// 63 % rise time (its loop is a cascade, not a first-order lag, so only near).
TEST(IdentifyVehicle, RecoversMassAndAttitudeLagFromASimulatedFlight) {
  const double true_mass_kg = 1.15 * kConfiguredMass_kg;
  const SimFlight f = flySim(true_mass_kg, 14.0);
  const HoverFit hover = identifyHover(f.poses, f.commands, params());
  ASSERT_TRUE(hover.ok) << hover.message;
  EXPECT_NEAR(hover.mass_kg, true_mass_kg, 0.03 * true_mass_kg) << hover.message;
  EXPECT_NEAR(hover.thrust_scale, kConfiguredMass_kg / hover.mass_kg, 1e-12);
  EXPECT_GE(hover.duration_s, 4.0);

  const double t63 = simRiseTime63(true_mass_kg);
  ASSERT_GT(t63, 0.05);
  const AttitudeFit attitude = identifyAttitude(f.poses, f.commands, params());
  ASSERT_TRUE(attitude.ok) << attitude.message;
  EXPECT_NEAR(attitude.time_constant_s, t63, 0.15 * t63)
      << "63 % rise " << t63 << " s; " << attitude.message;
  EXPECT_LT(std::fabs(attitude.roll_offset_rad), 0.3 * kDeg);
}

TEST(IdentifyVehicle, SaysWhatIsMissing) {
  const SimFlight f = flySim(kConfiguredMass_kg, 3.5);  // climbing and settling, no doublets
  IdentificationParams p = params();
  p.hover_min_total_s = 5.0;
  const HoverFit hover = identifyHover(f.poses, f.commands, p);
  EXPECT_FALSE(hover.ok);
  EXPECT_NE(hover.message.find("of hover"), std::string::npos) << hover.message;
  const AttitudeFit attitude = identifyAttitude(f.poses, f.commands, p);
  EXPECT_FALSE(attitude.ok);
  EXPECT_NE(attitude.message.find("stick steps"), std::string::npos) << attitude.message;
  EXPECT_FALSE(identifyHover({}, {}, p).ok);
}

}  // namespace
}  // namespace cbf_teleop
