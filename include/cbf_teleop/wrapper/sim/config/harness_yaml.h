// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
#pragma once

#include <yaml-cpp/yaml.h>

#include <string>
#include <vector>

#include "cbf_teleop/sim/falsifier.h"
#include "cbf_teleop/sim/perturbation.h"
#include "cbf_teleop/sim/stick_script.h"
#include "cbf_teleop/wrapper/flight/config/yaml_reader.h"

// The harness's values as YAML: the stick scripts, mocap outages and perturbations that falsify
// writes and falsify --replay, envelope --scripts and pilot_node (profile script) read.

namespace cbf_teleop {
namespace wrapper {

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
