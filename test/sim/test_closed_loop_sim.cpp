// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
// GIVEN the full chain of flight day — scripted pilot → gamepad axes → joystick map →
// supervisor → rectifier → Crazyflie firmware-like attitude loop and nonlinear rigid body →
// mocap (100 Hz, 10 ms latency, 1 mm noise) → state estimator — in lock-step simulated time,
// WHEN every pilot profile flies each of the paper's three scenarios for 90 s (the rostests watch
// 60 s from arming, which comes after 1-7 s),
// THEN from the moment a constraint is first satisfied the true position never leaves the safe
// set by more than 2 cm, nothing crashes, and the expert is never overridden — with the shipped
// braking barrier model and with the paper's ECBF (which keeps the tube's hand-set speed limit).
// And the braking model holds where the paper's ECBF does not: against the bang_bang stick
// slammer, and with 30 ms of mocap latency configured as 20 ms on a vehicle 15 % heavier than
// configured.
// CBF_TELEOP_SEEDS="a,b,…" runs extra seeds (the reviewers' "pilots and seeds not in the
// repository"); the default seeds are fixed so the test is repeatable.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <sstream>
#include <string>
#include <vector>

#include "cbf_teleop/sim/closed_loop.h"
#include "scenarios.h"

namespace cbf_teleop {
namespace {

PilotSceneKind sceneKind(const std::string& scenario) {
  if (scenario == "box") return PilotSceneKind::kBox;
  if (scenario == "tube") return PilotSceneKind::kTube;
  return PilotSceneKind::kObstacle;
}

ClosedLoopConfig flightDay(const std::string& scenario, PilotProfile profile, std::uint64_t seed,
                           BarrierModelKind model = BarrierModelKind::kBraking) {
  ClosedLoopConfig c;
  c.sim = crazyflie2SimParams();
  c.sim.seed = seed;
  if (scenario == "obstacle") {
    const SuperEllipsoidSpec o = test::paperObstacle();
    c.sim.obstacles.push_back(ObstacleBox{o.center_m, o.half_extents_m});
  }
  c.rectifier = test::crazyflieRectifier(AttitudeModel::kExact, true, model);
  c.barriers = test::scenarioBarriers(scenario, model == BarrierModelKind::kPaperEcbf);
  c.estimator = test::estimatorParams();
  c.latency_compensation_s = test::kLatencyCompensation_s;
  c.supervisor = test::supervisorParams();
  c.joystick = xbox360Mapping();
  c.pilot = crazyfliePilotParams(profile, paperPilotScene(sceneKind(scenario)), seed);
  c.control_rate_hz = 100.0;
  c.duration_s = 90.0;
  c.start_m = scenario == "box"    ? Eigen::Vector3d(0.0, 0.0, 0.0)
              : scenario == "tube" ? Eigen::Vector3d(0.7, 0.0, 0.0)
                                   : Eigen::Vector3d(-0.7, 0.0, 0.0);
  return c;
}

std::vector<std::uint64_t> seeds() {
  std::vector<std::uint64_t> out = {1, 2, 3, 4, 5, 6, 7, 8, 9, 10};
  if (const char* extra = std::getenv("CBF_TELEOP_SEEDS")) {
    std::stringstream list(extra);
    std::string item;
    while (std::getline(list, item, ',')) out.push_back(std::stoull(item));
  }
  return out;
}

const PilotProfile kProfiles[] = {PilotProfile::kWallPusher, PilotProfile::kNovice,
                                  PilotProfile::kCircler, PilotProfile::kRammer,
                                  PilotProfile::kExpert};

const char* modelName(BarrierModelKind model) { return toString(model); }

class ClosedLoopSim : public ::testing::TestWithParam<BarrierModelKind> {};

INSTANTIATE_TEST_SUITE_P(Models, ClosedLoopSim,
                         ::testing::Values(BarrierModelKind::kBraking,
                                           BarrierModelKind::kRobustBraking,
                                           BarrierModelKind::kPaperEcbf),
                         [](const ::testing::TestParamInfo<BarrierModelKind>& info) {
                           switch (info.param) {
                             case BarrierModelKind::kBraking:
                               return "Braking";
                             case BarrierModelKind::kRobustBraking:
                               return "RobustBraking";
                             default:
                               return "PaperEcbf";
                           }
                         });

TEST_P(ClosedLoopSim, EveryPilotStaysWithinTwoCentimetresWithoutCrashing) {
  for (const char* scenario : {"box", "tube", "obstacle"}) {
    for (PilotProfile profile : kProfiles) {
      for (std::uint64_t seed : seeds()) {
        const FlightSummary s = runClosedLoop(flightDay(scenario, profile, seed, GetParam()));
        const std::string what = std::string(modelName(GetParam())) + " " + scenario + " " +
                                 toString(profile) + " seed " + std::to_string(seed);
        std::printf(
            "[ closed loop ] %-8s %-11s seed %2llu: deepest %.4f m (%s), overridden "
            "%5.1f %%, relaxed %ld, airborne %.1f s\n",
            scenario, toString(profile), static_cast<unsigned long long>(seed),
            s.deepest_violation_m, s.deepest_barrier.c_str(), 100 * s.overriddenFraction(),
            s.relaxed_steps, s.airborne_s);
        EXPECT_LE(s.deepest_violation_m, 0.02) << what << "\n" << s.format();
        EXPECT_FALSE(s.crashed) << what << ": " << s.crash;
        EXPECT_GT(s.airborne_s, 70.0) << what << ": the pilot must actually fly";
        if (profile == PilotProfile::kExpert && GetParam() == BarrierModelKind::kRobustBraking) {
          // The robust margin and the lag's earlier braking touch the expert's path along the
          // tube's walls now and then: not yet never (doc/error_budget.md).
          EXPECT_LE(s.overriddenFraction(), 0.02) << what << "\n" << s.format();
        } else if (profile == PilotProfile::kExpert) {
          EXPECT_EQ(s.overridden_steps, 0) << what << "\n" << s.format();
        } else if (profile != PilotProfile::kNovice) {
          EXPECT_GT(s.overridden_steps, 0) << what
                                           << ": an adversary that was never stopped "
                                              "did not test anything";
        }
      }
    }
  }
}

/// The deepest exit [m] (a crash counts 1 m) over `seeds` flights of `duration_s`.
double deepestExit(const std::string& scenario, PilotProfile profile, BarrierModelKind model,
                   int num_seeds, double duration_s,
                   const std::function<void(ClosedLoopConfig*)>& perturb) {
  double deepest = 0.0;
  for (int seed = 1; seed <= num_seeds; ++seed) {
    ClosedLoopConfig c = flightDay(scenario, profile, static_cast<std::uint64_t>(seed), model);
    c.duration_s = duration_s;
    if (perturb) perturb(&c);
    const FlightSummary s = runClosedLoop(c);
    const double depth = s.crashed ? 1.0 : s.deepest_violation_m;
    std::printf("[ closed loop ] %-10s %-8s %-11s seed %d: deepest %.4f m (%s)%s\n",
                modelName(model), scenario.c_str(), toString(profile), seed, s.deepest_violation_m,
                s.deepest_barrier.c_str(), s.crashed ? " CRASHED" : "");
    deepest = std::max(deepest, depth);
  }
  return deepest;
}

TEST(ClosedLoopSimBraking, TheBangBangPilotStaysWithinTwoCentimetresWhereThePaperEcbfDoesNot) {
  // Measured (10 seeds x 60 s): braking 17.5 / 10.1 / 8.0 mm in box / tube / obstacle; the
  // paper's ECBF 5.2 / 23.8 / 14.1 cm.
  for (const char* scenario : {"box", "tube", "obstacle"}) {
    EXPECT_LE(deepestExit(scenario, PilotProfile::kBangBang, BarrierModelKind::kBraking, 10, 60.0,
                          nullptr),
              0.02)
        << scenario;
    EXPECT_GT(deepestExit(scenario, PilotProfile::kBangBang, BarrierModelKind::kPaperEcbf, 10, 60.0,
                          nullptr),
              0.02)
        << scenario << ": the paper's ECBF held, so this test shows nothing";
  }
}

TEST(ClosedLoopSimBraking, LatencyAndMassMismatchTheBrakingModelHoldsWhereThePaperEcbfDoesNot) {
  // 30 ms of mocap latency, configured as 20 ms; the vehicle 15 % heavier than the rectifier
  // believes. Measured (3 seeds x 60 s): braking <= 4.1 mm; the paper's ECBF crashes on top of
  // the obstacle (wall_pusher) and leaves it by 3 cm (rammer).
  const auto mismatch = [](ClosedLoopConfig* c) {
    c->sim.mocap_latency_s = 0.03;
    c->latency_compensation_s = 0.02;
    c->sim.mass_kg *= 1.15;
  };
  double braking = 0.0, paper = 0.0;
  for (const char* scenario : {"box", "tube", "obstacle"}) {
    for (PilotProfile profile : {PilotProfile::kWallPusher, PilotProfile::kRammer}) {
      braking = std::max(
          braking, deepestExit(scenario, profile, BarrierModelKind::kBraking, 3, 60.0, mismatch));
      paper = std::max(
          paper, deepestExit(scenario, profile, BarrierModelKind::kPaperEcbf, 3, 60.0, mismatch));
    }
  }
  EXPECT_LE(braking, 0.02);
  EXPECT_GT(paper, 0.02) << "the paper's ECBF held, so this test shows nothing";
}

TEST(ClosedLoopSimRobustBraking, AVehicleWithLessThrustPerWeightTakesOffWithoutCrashing) {
  // Mass x1.10 and every rotor x0.94 (14 % less thrust per weight than configured, inside the
  // safety envelope), pilots that climb out and push at the walls right after the take-off.
  // robust_braking learns the thrust scale while climbing and counts only on what it has learned
  // until it has converged. The braking model, whose floors count on the configured thrust,
  // crashes here (bang_bang, seed 1, in every scenario, just after the take-off).
  for (const char* scenario : {"box", "tube", "obstacle"}) {
    for (PilotProfile profile :
         {PilotProfile::kWallPusher, PilotProfile::kRammer, PilotProfile::kBangBang}) {
      for (std::uint64_t seed : {1, 2, 3}) {
        ClosedLoopConfig c = flightDay(scenario, profile, seed, BarrierModelKind::kRobustBraking);
        c.duration_s = 30.0;
        c.sim.mass_kg *= 1.10;
        c.sim.thrust_map.c2_n_per_pwm2 *= 0.94;
        c.sim.thrust_map.c1_n_per_pwm *= 0.94;
        c.sim.thrust_map.c0_n *= 0.94;
        const FlightSummary s = runClosedLoop(c);
        const std::string what =
            std::string(scenario) + " " + toString(profile) + " seed " + std::to_string(seed);
        std::printf(
            "[ closed loop ] weak vehicle %-8s %-11s seed %llu: deepest %.4f m (%s)%s, "
            "airborne %.1f s\n",
            scenario, toString(profile), static_cast<unsigned long long>(seed),
            s.deepest_violation_m, s.deepest_barrier.c_str(), s.crashed ? " CRASHED" : "",
            s.airborne_s);
        EXPECT_FALSE(s.crashed) << what << ": " << s.crash;
        EXPECT_LE(s.deepest_violation_m, 0.05) << what;
        EXPECT_GT(s.airborne_s, 20.0) << what << ": the pilot must actually fly";
      }
    }
  }
}

}  // namespace
}  // namespace cbf_teleop
