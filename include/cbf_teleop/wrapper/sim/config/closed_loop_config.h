// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "cbf_teleop/sim/closed_loop.h"
#include "cbf_teleop/sim/pilot.h"

namespace cbf_teleop {
namespace wrapper {

/// The lock-step flight sim.launch flies, from the package's parameter files in `config_dir`
/// merged as the launch files merge them: rectifier_node's crazyflie2.yaml, rectifier.yaml,
/// joystick/xbox360.yaml and scenarios/<scenario>.yaml; quadrotor_sim_node's sim.yaml and the
/// scenario (its obstacles) with sim.launch's start point (box (0, 0), tube (0.7, 0), obstacle
/// (0.73, 0), on the floor); pilot_node's vehicle, joystick and scenario with `profile` and
/// `seed` (a script profile starts with an empty script: set ClosedLoopConfig::pilot.script).
/// The pilot does not land (pilot.duration_s = +∞); duration_s is left at 60 s. Every error as
/// "file or key: rule"; *out is complete only when the list is empty.
std::vector<std::string> loadClosedLoopConfig(const std::string& config_dir,
                                              const std::string& scenario, PilotProfile profile,
                                              std::uint64_t seed, ClosedLoopConfig* out);

}  // namespace wrapper
}  // namespace cbf_teleop
