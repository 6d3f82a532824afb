// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "cbf_teleop/sim/closed_loop.h"
#include "cbf_teleop/sim/falsifier.h"
#include "cbf_teleop/sim/perturbation.h"

namespace cbf_teleop {

/// A pilot of the envelope run: a profile, or (kScript, kWallScript) a stick script such as the
/// falsifier's worst flight.
struct EnvelopePilot {
  std::string name;  ///< For the table: the profile's name, or e.g. "falsifier:tube:1".
  PilotProfile profile = PilotProfile::kExpert;
  std::vector<StickSegment> script;  ///< kScript and kWallScript only.
  /// Mocap outages of every flight of this pilot (closed-loop time), e.g. the falsifier's.
  std::vector<MocapOutage> mocap_outages;
};

/// One scenario of the envelope run: its nominal flight (vehicle, rectifier, barriers, start;
/// the pilot's profile, seed and script are replaced per flight) and the pilots that fly it.
struct EnvelopeScenario {
  std::string name;
  ClosedLoopConfig nominal;
  std::vector<EnvelopePilot> pilots;
};

/// What the envelope run flies.
struct EnvelopeSpec {
  std::vector<EnvelopeScenario> scenarios;
  int flights = 0;         ///< In all, ≥ 1.
  double flight_s = 30.0;  ///< Closed-loop duration of each flight [s], ≥ kPilotFlightStart_s.
  std::uint64_t seed = 1;  ///< Seeds the perturbations, simulators and pilots.
  bool perturb = true;     ///< False: every flight nominal (Perturbation()).
  /// Share of the flights, in [0, 1], that perturb one axis of safetyEnvelopeAxes() alone (the
  /// others nominal), the axes in turn: the one-at-a-time sweeps the envelope edges come from.
  /// The other flights draw every axis at once.
  double single_axis_fraction = 0.0;
  PerturbationRanges ranges = safetyEnvelopeRanges();
  int threads = 1;  ///< Flights flown in parallel, in [1, 64]; the result does not depend on it.

  /// Every violated rule as "key: rule" (empty when valid).
  std::vector<std::string> validate() const;
};

/// The pilots that slam the sticks without regard for the vehicle: bang_bang, the yawing slammer
/// and stick scripts (the falsifier's flights).
bool isAdversary(PilotProfile profile);

/// One flight of the envelope run.
struct EnvelopeFlight {
  int scenario = 0;        ///< Index into EnvelopeSpec::scenarios.
  int pilot = 0;           ///< Index into that scenario's pilots.
  bool trimmer = false;    ///< The pilot is the trimming expert.
  bool adversary = false;  ///< isAdversary() of the pilot's profile.
  int single_axis = -1;    ///< The one axis perturbed, or −1: all of them.
  Perturbation perturbation;
  bool inside_target = false;  ///< insideTargetEnvelope(perturbation).
  FlightScore score;
  long steps = 0;  ///< Rectifier steps while armed.
  long overridden_steps = 0;
  long significant_overrides = 0;   ///< ‖û − u‖ > kOverrideThreshold_mps2.
  double deviation_sum_mps2 = 0.0;  ///< Σ ‖û − u‖ [m/s²].
  /// FlightSummary::overrides_by_distance.
  std::array<OverrideBin, kOverrideDistanceBins> overrides_by_distance{};
  double airborne_s = 0.0;
  bool finite_commands = true;  ///< Every command sent to the vehicle was finite.
};

/// Flight i flies scenario i mod S, that scenario's pilot (i div S) mod P, a perturbation drawn
/// with a seed made from (seed, i) (or none), and simulator and pilot seeds made from them too:
/// any flight can be flown again alone from (spec, i) (envelopeFlightConfig()). `progress`
/// (optional) is called after every flight with the number done, one call at a time.
std::vector<EnvelopeFlight> runEnvelope(const EnvelopeSpec& spec,
                                        const std::function<void(int)>& progress = nullptr);

/// The closed-loop configuration of flight i of runEnvelope() (what it flies), its perturbation
/// in *perturbation and the axis it perturbs alone (−1: all) in *single_axis (if not null).
ClosedLoopConfig envelopeFlightConfig(const EnvelopeSpec& spec, int i, Perturbation* perturbation,
                                      int* single_axis = nullptr);

/// One axis of the table: a perturbation's magnitude along it (|error| for two-sided ones,
/// max(s, 1/s) of the motor-lag scale s) and its bins.
struct EnvelopeAxis {
  const char* name;
  const char* unit;
  double (*magnitude)(const Perturbation&);
  /// Copies this axis' fields from one perturbation to another (the one-at-a-time sweeps).
  void (*take)(const Perturbation& from, Perturbation* to);
  std::vector<double> bin_edges;  ///< Increasing; values past the last edge go in the last bin.
};

/// The axes of the safety envelope's perturbations, in table units (ms, Hz, %, ×, deg, m/s², mm).
std::vector<EnvelopeAxis> safetyEnvelopeAxes();

/// Flights, exits deeper than exit_m, worst depth, crashes, the share of the rectifier steps
/// overridden by more than kOverrideThreshold_mps2 (of every pilot, and of the trimming expert
/// alone), and the mean ‖û − u‖, over a set of flights.
struct EnvelopeStats {
  int flights = 0;
  int exits = 0;
  double worst_m = 0.0;
  int crashes = 0;
  long steps = 0;
  long overridden = 0;
  double deviation_sum_mps2 = 0.0;
  long trimmer_steps = 0;
  long trimmer_overridden = 0;
  void add(const EnvelopeFlight& f, double exit_m);
  double overriddenPercent() const;
  double trimmerOverriddenPercent() const;
  double meanDeviation_mps2() const;
};

/// Where the envelope ends along one axis, from the one-at-a-time flights of that axis (the
/// others nominal) with the adversaries or the other pilots: the smallest magnitude of a flight
/// that exited by more than exit_m or crashed (failed = false when none did: it holds over the
/// whole range flown).
struct EnvelopeEdge {
  bool failed = false;
  double first_failure = 0.0;  ///< In the axis' unit.
  double largest_flown = 0.0;  ///< Largest magnitude flown among those flights.
  int flights = 0;
  int failures = 0;
};
EnvelopeEdge envelopeEdge(const std::vector<EnvelopeFlight>& flights,
                          const std::vector<EnvelopeAxis>& axes, std::size_t axis, bool adversaries,
                          double exit_m);

}  // namespace cbf_teleop
