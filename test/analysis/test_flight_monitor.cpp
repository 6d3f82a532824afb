// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
// FlightMonitor's overrides: GIVEN rectifier steps at chosen distances from the paper's box walls
// with chosen ‖û − u‖ THEN only changes above kOverrideThreshold_mps2 count as overrides a pilot
// notices, each step lands in the bin of the nearest wall's distance at the last true position
// (outside in a bin of its own), and the mean ‖û − u‖ is the hand value.
#include <gtest/gtest.h>

#include <Eigen/Core>

#include "cbf_teleop/analysis/flight_monitor.h"
#include "scenarios.h"

namespace cbf_teleop {
namespace {

TEST(FlightMonitor, CountsOverridesAboveTheThresholdByDistanceToTheNearestWall) {
  FlightMonitor m(test::scenarioBarriers("box", false));  // x, y in [-1, 1], z in [0.6, 1].
  const Expertise e;
  // 3 cm from x_max: one step just above the threshold, one just below, one unchanged.
  m.addTruth(0.00, Eigen::Vector3d(0.97, 0.0, 0.8));
  m.addRectifierStep(true, false, kOverrideThreshold_mps2 + 1e-9, e);
  m.addRectifierStep(true, false, kOverrideThreshold_mps2, e);
  m.addRectifierStep(false, false, 0.0, e);
  // 12 cm from the ceiling (z 0.88), farther from every other wall.
  m.addTruth(0.01, Eigen::Vector3d(0.0, 0.0, 0.88));
  m.addRectifierStep(true, false, 1.5, e);
  // 5 cm from x_max (and a hair more in floating point): the bin at or above its lower edge.
  m.addTruth(0.02, Eigen::Vector3d(0.95, 0.0, 0.8));
  m.addRectifierStep(false, false, 0.05, e);
  // 2 cm outside y_min.
  m.addTruth(0.03, Eigen::Vector3d(0.0, -1.02, 0.8));
  m.addRectifierStep(true, true, 3.0, e);

  const FlightSummary& s = m.summary();
  EXPECT_EQ(s.steps, 6);
  EXPECT_EQ(s.overridden_steps, 4);
  EXPECT_EQ(s.significant_overrides, 3);
  EXPECT_DOUBLE_EQ(s.significantOverrideFraction(), 0.5);
  EXPECT_NEAR(s.meanDeviation_mps2(), (2 * kOverrideThreshold_mps2 + 1e-9 + 1.5 + 0.05 + 3.0) / 6,
              1e-12);
  const auto& b = s.overrides_by_distance;
  EXPECT_EQ(b[0].steps, 1);  // Outside.
  EXPECT_EQ(b[0].overridden, 1);
  EXPECT_EQ(b[2].steps, 3);  // [2, 5 cm).
  EXPECT_EQ(b[2].overridden, 1);
  EXPECT_EQ(b[4].steps, 1);  // [10, 15 cm).
  EXPECT_EQ(b[4].overridden, 1);
  EXPECT_EQ(b[3].steps, 1);  // [5, 10 cm).
  EXPECT_EQ(b[3].overridden, 0);
  long total = 0;
  for (const OverrideBin& bin : b) total += bin.steps;
  EXPECT_EQ(total, s.steps);
}

TEST(FlightMonitor, AVehicleFarFromEveryWallFallsInTheLastBin) {
  BoxSpec room;
  room.name = "room";
  room.min_m = Eigen::Vector3d(-5, -5, -5);
  room.max_m = Eigen::Vector3d(5, 5, 5);
  std::vector<NamedBarrier> barriers;
  ASSERT_TRUE(buildBarriers({room}, test::splitPoles(), &barriers).empty());
  FlightMonitor m(barriers);
  m.addTruth(0.0, Eigen::Vector3d::Zero());
  m.addRectifierStep(true, false, 0.5, Expertise());
  EXPECT_EQ(m.summary().overrides_by_distance.back().steps, 1);
  EXPECT_EQ(m.summary().overrides_by_distance.back().overridden, 1);
}

}  // namespace
}  // namespace cbf_teleop
