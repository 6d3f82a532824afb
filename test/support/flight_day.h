// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
// The lock-step closed loop of flight day as the shipped files describe it, for the harness's
// tests and benchmarks, which cannot read the files: test_shipped_files checks that
// wrapper::loadClosedLoopConfig() of config/ flies the same flights bit for bit.
#pragma once

#include <cstdint>
#include <string>

#include "cbf_teleop/sim/closed_loop.h"
#include "scenarios.h"

namespace cbf_teleop {
namespace test {

/// `profile` with `seed` in the paper's `scenario` (box, tube, obstacle), the vehicle, the
/// rectifier with `model`, the estimator, the supervisor and the xbox360 gamepad as in config/,
/// the simulated Crazyflie standing at the scenario's start point. The paper's ECBF gets the
/// tube's hand-set speed limit it needs (the shipped braking model derives its own).
inline ClosedLoopConfig flightDayConfig(const std::string& scenario, PilotProfile profile,
                                        std::uint64_t seed,
                                        BarrierModelKind model = BarrierModelKind::kBraking) {
  ClosedLoopConfig c;
  c.sim = crazyflie2SimParams();
  c.sim.seed = seed;
  if (scenario == "obstacle") {
    const SuperEllipsoidSpec o = paperObstacle();
    c.sim.obstacles.push_back(ObstacleBox{o.center_m, o.half_extents_m});
  }
  c.rectifier = crazyflieRectifier(AttitudeModel::kExact, true, model);
  c.barriers = scenarioBarriers(scenario, model == BarrierModelKind::kPaperEcbf);
  c.estimator = estimatorParams();
  c.latency_compensation_s = kLatencyCompensation_s;
  c.supervisor = supervisorParams();
  c.joystick = xbox360Mapping();
  PilotSceneKind kind = PilotSceneKind::kBox;
  parsePilotSceneKind(scenario, &kind);
  c.pilot = crazyfliePilotParams(profile, paperPilotScene(kind), seed);
  c.start_m = simStartPoint(scenario);
  return c;
}

}  // namespace test
}  // namespace cbf_teleop
