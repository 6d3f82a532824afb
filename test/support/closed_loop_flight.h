// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
// A flight-day closed loop with the package's shipped numbers (scenarios.h): the configuration
// the closed-loop tests of the analysis and the training log fly.
#pragma once

#include <string>

#include "cbf_teleop/sim/closed_loop.h"
#include "scenarios.h"

namespace cbf_teleop {
namespace test {

/// `profile` flies `scenario` ("box", "tube" or "obstacle") with the braking barrier model, the
/// derived tube speed limit, 100 Hz control and the pilot's seed `seed` (the simulator's too),
/// starting on the floor where the scripted pilots expect it.
inline ClosedLoopConfig flightDayConfig(const std::string& scenario, PilotProfile profile,
                                        std::uint64_t seed) {
  ClosedLoopConfig c;
  c.sim = crazyflie2SimParams();
  c.sim.seed = seed;
  if (scenario == "obstacle") {
    const SuperEllipsoidSpec o = paperObstacle();
    c.sim.obstacles.push_back(ObstacleBox{o.center_m, o.half_extents_m});
  }
  c.rectifier = crazyflieRectifier(AttitudeModel::kExact, true, BarrierModelKind::kBraking);
  c.barriers = scenarioBarriers(scenario, false);
  c.estimator = estimatorParams();
  c.latency_compensation_s = kLatencyCompensation_s;
  c.supervisor = supervisorParams();
  c.joystick = xbox360Mapping();
  const PilotSceneKind kind = scenario == "box"    ? PilotSceneKind::kBox
                              : scenario == "tube" ? PilotSceneKind::kTube
                                                   : PilotSceneKind::kObstacle;
  c.pilot = crazyfliePilotParams(profile, paperPilotScene(kind), seed);
  c.control_rate_hz = 100.0;
  c.start_m = scenario == "box"    ? Eigen::Vector3d(0.0, 0.0, 0.0)
              : scenario == "tube" ? Eigen::Vector3d(0.7, 0.0, 0.0)
                                   : Eigen::Vector3d(-0.7, 0.0, 0.0);
  return c;
}

}  // namespace test
}  // namespace cbf_teleop
