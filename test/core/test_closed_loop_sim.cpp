// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
// GIVEN the full chain of flight day — scripted pilot → gamepad axes → joystick map →
// supervisor → rectifier → Crazyflie firmware-like attitude loop and nonlinear rigid body →
// mocap (100 Hz, 10 ms latency, 1 mm noise) → state estimator — in lock-step simulated time,
// WHEN every pilot profile flies each of the paper's three scenarios for 90 s (the rostests watch
// 60 s from arming, which comes after 1-7 s),
// THEN from the moment a constraint is first satisfied the true position never leaves the safe
// set by more than 2 cm, nothing crashes, and the expert is never overridden.
// CBF_TELEOP_SEEDS="a,b,…" runs extra seeds (the reviewers' "pilots and seeds not in the
// repository"); the default seeds are fixed so the test is repeatable.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <string>
#include <vector>

#include "cbf_teleop/core/closed_loop.h"
#include "scenarios.h"

namespace cbf_teleop {
namespace {

PilotSceneKind sceneKind(const std::string& scenario) {
  if (scenario == "box") return PilotSceneKind::kBox;
  if (scenario == "tube") return PilotSceneKind::kTube;
  return PilotSceneKind::kObstacle;
}

ClosedLoopConfig flightDay(const std::string& scenario, PilotProfile profile, std::uint64_t seed) {
  ClosedLoopConfig c;
  c.sim = crazyflie2SimParams();
  c.sim.seed = seed;
  if (scenario == "obstacle") {
    const SuperEllipsoidSpec o = test::paperObstacle();
    c.sim.obstacles.push_back(ObstacleBox{o.center_m, o.half_extents_m});
  }
  c.rectifier = test::crazyflieRectifier(AttitudeModel::kExact, true);
  c.barriers = test::scenarioBarriers(scenario);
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

TEST(ClosedLoopSim, EveryPilotStaysWithinTwoCentimetresWithoutCrashing) {
  for (const char* scenario : {"box", "tube", "obstacle"}) {
    for (PilotProfile profile : kProfiles) {
      for (std::uint64_t seed : seeds()) {
        const FlightSummary s = runClosedLoop(flightDay(scenario, profile, seed));
        const std::string what =
            std::string(scenario) + " " + toString(profile) + " seed " + std::to_string(seed);
        std::printf(
            "[ closed loop ] %-8s %-11s seed %2llu: deepest %.4f m (%s), overridden "
            "%5.1f %%, relaxed %ld, airborne %.1f s\n",
            scenario, toString(profile), static_cast<unsigned long long>(seed),
            s.deepest_violation_m, s.deepest_barrier.c_str(), 100 * s.overriddenFraction(),
            s.relaxed_steps, s.airborne_s);
        EXPECT_LE(s.deepest_violation_m, 0.02) << what << "\n" << s.format();
        EXPECT_FALSE(s.crashed) << what << ": " << s.crash;
        EXPECT_GT(s.airborne_s, 70.0) << what << ": the pilot must actually fly";
        if (profile == PilotProfile::kExpert) {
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

}  // namespace
}  // namespace cbf_teleop
