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
/// merged as the launch files merge them (rectifierNodeFiles(), simNodeFiles(),
/// pilotNodeFiles() of `scenario` with the xbox360 gamepad): the simulated vehicle stands at the
/// scenario's sim_start_m; the pilot flies `profile` with `seed`, which also seeds the simulator
/// (wind, mocap noise), as sim.launch's seed:= does (a script profile starts with an empty
/// script: set ClosedLoopConfig::pilot.script); the pilot does not land (pilot.duration_s = +∞);
/// duration_s is left at 60 s. Every error as "file or key: rule"; *out is complete only when
/// the list is empty.
std::vector<std::string> loadClosedLoopConfig(const std::string& config_dir,
                                              const std::string& scenario, PilotProfile profile,
                                              std::uint64_t seed, ClosedLoopConfig* out);

}  // namespace wrapper
}  // namespace cbf_teleop
