// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
#pragma once

#include <yaml-cpp/yaml.h>

#include <cstdint>
#include <string>
#include <vector>

#include "cbf_teleop/sim/closed_loop.h"
#include "cbf_teleop/sim/falsifier.h"
#include "cbf_teleop/sim/perturbation.h"
#include "cbf_teleop/sim/pilot.h"
#include "cbf_teleop/wrapper/flight/yaml_reader.h"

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

/// Reads a stick script, a list of maps {duration_s, roll, pitch, yaw, thrust} under `key`
/// (StickSegment's fields and ranges), reporting errors by key.
std::vector<StickSegment> readStickScript(YamlReader& parent, const std::string& key);

/// Writes `script` as such a list (every number to 17 significant digits: reads back exactly).
void emitStickScript(const std::vector<StickSegment>& script, YAML::Emitter* out);

/// Reads mocap outages, a list of maps {start_s, duration_s} under `key` (MocapOutage's fields
/// and rules), reporting errors by key; none when the key is absent.
std::vector<MocapOutage> readMocapOutages(YamlReader& parent, const std::string& key);

/// Writes `outages` as such a list (every number to 17 significant digits: reads back exactly).
void emitMocapOutages(const std::vector<MocapOutage>& outages, YAML::Emitter* out);

/// Reads the attack of a `falsify --out` file from its `falsifier` map (mocap_outages, optional)
/// and its `pilot` map (profile: script or wall_script; script), errors by key.
FalsifierAttack readFalsifierAttack(YamlReader& falsifier, YamlReader& pilot);

/// Writes the attack's `pilot` map (profile and script); its outages go in the falsifier map
/// (emitMocapOutages()).
void emitFalsifierPilot(const FalsifierAttack& attack, YAML::Emitter* out);

/// Reads a Perturbation from a map of its field names (trim_rad and wind_mps2 as [x, y]); every
/// field is required. Validates it.
Perturbation readPerturbation(YamlReader& reader);

/// Writes `p` as such a map, exactly.
void emitPerturbation(const Perturbation& p, YAML::Emitter* out);

/// A falsify --out file: the flight the falsifier found (falsify --replay, envelope --scripts
/// and error_budget --worst fly it again).
struct FalsifierFlightFile {
  std::string scenario;
  double flight_s = 0.0;  ///< After the take-off [s].
  double score_m = 0.0;   ///< As recorded.
  bool crashed = false;   ///< As recorded (a file without `crash` did not).
  Perturbation perturbation;
  FalsifierAttack attack;
};

/// Reads `path` into *out; every problem as "path: why" (empty when *out is complete).
std::vector<std::string> readFalsifierFlightFile(const std::string& path, FalsifierFlightFile* out);

/// The non-empty items of a comma-separated list ("a,,b" → {"a", "b"}).
std::vector<std::string> splitCommaList(const std::string& list);

}  // namespace wrapper
}  // namespace cbf_teleop
