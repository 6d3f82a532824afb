// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
// The error budget (sim/error_budget.h): GIVEN a closed-loop flight with a known error (a trim,
// a thrust map that is off) WHEN its budget is measured THEN the parts add up to the total at
// every step, the known error lands in its own column with the size physics says, and a nominal
// vehicle has none of it.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "cbf_teleop/sim/error_budget.h"
#include "cbf_teleop/sim/perturbation.h"
#include "scenarios.h"

namespace cbf_teleop {
namespace {

constexpr double kDeg = M_PI / 180.0;

double part(const BudgetStep& s, BudgetSource source) {
  return s.source_mps2[static_cast<int>(source)];
}

/// The expert's figure-eight in the paper's box, judged against one far barrier: `wall` is
/// "x_max" (x ≤ 2 m, the others 5 m away) or "z_min" (z ≥ −0.5 m, the others far).
ClosedLoopConfig flight(const std::string& wall, const Perturbation& p) {
  ClosedLoopConfig c;
  c.sim = crazyflie2SimParams();
  c.rectifier = test::crazyflieRectifier(AttitudeModel::kExact, true, BarrierModelKind::kBraking);
  BoxSpec box;
  box.name = "box";
  box.min_m = Eigen::Vector3d(-5.0, -5.0, wall == "z_min" ? -0.5 : -5.0);
  box.max_m = Eigen::Vector3d(wall == "x_max" ? 2.0 : 5.0, 5.0, 5.0);
  buildBarriers({box}, test::splitPoles(), &c.barriers);
  c.estimator = test::estimatorParams();
  c.latency_compensation_s = test::kLatencyCompensation_s;
  c.supervisor = test::supervisorParams();
  c.joystick = xbox360Mapping();
  c.pilot = crazyfliePilotParams(PilotProfile::kExpert, paperPilotScene(PilotSceneKind::kBox), 1);
  c.duration_s = 25.0;
  applyPerturbation(p, &c);
  return c;
}

std::vector<BudgetStep> stepsAt(const FlightBudget& b, const std::string& barrier) {
  std::vector<BudgetStep> out;
  for (const BudgetStep& s : b.steps) {
    if (b.barrier_names[s.barrier] == "box/" + barrier && s.t_s > kPilotFlightStart_s) {
      out.push_back(s);
    }
  }
  return out;
}

double mean(const std::vector<BudgetStep>& steps, BudgetSource source) {
  double sum = 0.0;
  for (const BudgetStep& s : steps) sum += part(s, source);
  return steps.empty() ? NAN : sum / steps.size();
}

TEST(ErrorBudget, ThePartsAddUpToThePredictionErrorAtEveryStep) {
  Perturbation p;
  p.trim_rad = Eigen::Vector2d(1.0 * kDeg, -1.5 * kDeg);
  p.thrust_scale = 0.9;
  p.mass_scale = 1.05;
  p.wind_mps2 = Eigen::Vector2d(0.1, 0.2);
  p.radio_latency_s = 0.015;
  p.latency_config_error_s = 0.005;
  const FlightBudget b = measureFlightBudget(flight("x_max", p));
  ASSERT_GT(b.steps.size(), 1000u);
  for (const BudgetStep& s : b.steps) {
    double sum = 0.0;
    for (double v : s.source_mps2) sum += v;
    ASSERT_NEAR(sum, s.total_mps2, 1e-9) << "t = " << s.t_s;
  }
}

TEST(ErrorBudget, ANominalVehicleHasNoTrimWindThrustOrLatencyError) {
  const FlightBudget b = measureFlightBudget(flight("x_max", Perturbation()));
  const std::vector<BudgetStep> steps = stepsAt(b, "x_max");
  ASSERT_GT(steps.size(), 1000u);
  for (const BudgetStep& s : steps) {
    ASSERT_EQ(part(s, BudgetSource::kTrim), 0.0);
    ASSERT_EQ(part(s, BudgetSource::kWind), 0.0);
    ASSERT_EQ(part(s, BudgetSource::kThrustMass), 0.0);
    ASSERT_EQ(part(s, BudgetSource::kLatency), 0.0);
  }
}

TEST(ErrorBudget, ATrimPushesAlongTheBodyAxisByGSinTrim) {
  Perturbation p;
  p.trim_rad = Eigen::Vector2d(0.0, 2.0 * kDeg);  // pitch: the thrust leans towards body +x
  const std::vector<BudgetStep> steps = stepsAt(measureFlightBudget(flight("x_max", p)), "x_max");
  ASSERT_GT(steps.size(), 1000u);
  // Yaw held at 0 and hovering: +x is out of x ≤ 2 m, by g·sin(2°) = 0.342 m/s².
  EXPECT_NEAR(mean(steps, BudgetSource::kTrim), kGravity_mps2 * std::sin(2.0 * kDeg), 0.02);
  EXPECT_NEAR(mean(steps, BudgetSource::kWind), 0.0, 1e-12);
}

TEST(ErrorBudget, AWeakThrustMapPullsTowardsTheFloorByItsShareOfG) {
  Perturbation p;
  p.thrust_scale = 0.9;  // every rotor gives 10 % less than the map says
  const std::vector<BudgetStep> steps = stepsAt(measureFlightBudget(flight("z_min", p)), "z_min");
  ASSERT_GT(steps.size(), 1000u);
  // Out of z ≥ −0.5 m is down: the map's thrust is 1/0.9 of the truth, about hover, so the
  // vehicle has (1 − 0.9)·g/0.9 ≈ 1.09 m/s² less than the configured map believes.
  EXPECT_NEAR(mean(steps, BudgetSource::kThrustMass), 0.1 * kGravity_mps2 / 0.9, 0.1);
}

TEST(ErrorBudget, EveryBrakingModelBrakesBeforeTheWallAndNotBeforeItsCurve) {
  // From 1 m/s straight at a wall: the first-order recovery (α) starts changing the command ahead
  // of the braking curve's own onset, where v_max(h) = 1 m/s; never later than the wall, and a
  // model that took the hover height for the ground (and never braked) would read +∞.
  const BrakingModelParams b = test::crazyflieBraking();
  BrakingGains gains;
  gains.braking_mps2 = b.horizontal_budget_fraction * kGravity_mps2 * std::tan(30.0 * kDeg);
  gains.wall_gain_per_s = b.horizontal_wall_gain_per_s;
  gains.rate_per_s = b.horizontal_rate_per_s;
  const double curve_m = brakingHeight(gains, 1.0);
  for (BarrierModelKind model : {BarrierModelKind::kBraking, BarrierModelKind::kRobustBraking}) {
    SCOPED_TRACE(toString(model));
    const double onset =
        brakingOnset_m(test::crazyflieRectifier(AttitudeModel::kExact, true, model), 1.0);
    EXPECT_GT(onset, curve_m);
    EXPECT_LT(onset, 1.5);
  }
}

}  // namespace
}  // namespace cbf_teleop
