// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
#pragma once

#include <Eigen/Core>

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "cbf_teleop/sim/closed_loop.h"
#include "cbf_teleop/sim/pilot.h"

namespace cbf_teleop {

/// Settings of the adversarial search (falsify()). No physical defaults to get wrong: the
/// defaults search 12 segments of 0.3–2 s and two mocap outages of 0.1–0.5 s over 15 s of flight
/// after the takeoff, 2000 flights.
struct FalsifierParams {
  int segments = 12;             ///< Stick segments per flight, in [1, 200].
  double min_segment_s = 0.3;    ///< Shortest hold [s], > 0.
  double max_segment_s = 2.0;    ///< Longest hold [s], ≥ min_segment_s, ≤ 60.
  double flight_s = 15.0;        ///< Flown after the takeoff script [s], in (0, 600].
  int budget = 2000;             ///< Flights in all, ≥ 1.
  int population = 40;           ///< Flights per generation, ≥ 2.
  int generations = 10;          ///< Generations per restart, ≥ 1.
  double elite_fraction = 0.15;  ///< Share of a generation the next is fitted to, in (0, 0.5].
  double smoothing = 0.7;        ///< Weight of the new fit in the mean and std, in (0, 1].
  double min_std = 0.03;         ///< Floor of the per-coordinate std (unit cube), in [0, 0.5].
  double yaw_max = 1.0;          ///< |yaw stick| searched, in [0, 1].
  /// Mocap outages searched per flight, in [0, 8]: each one starts anywhere in the flight after
  /// the takeoff and lasts [min_outage_s, max_outage_s], or is switched off (a fifth of its
  /// duration coordinate), so the search can do without it.
  int outages = 2;
  double min_outage_s = 0.1;  ///< Shortest outage [s], > 0.
  double max_outage_s = 0.5;  ///< Longest outage [s], ≥ min_outage_s, ≤ flight_s.
  /// Read each segment's roll and pitch against the wall nearest to the vehicle (into it and
  /// along it, PilotProfile::kWallScript) instead of in the body frame: a search over slides
  /// along whatever wall the flight comes to, the yawing slammer's way.
  bool wall_relative = false;
  std::uint64_t seed = 1;  ///< Seeds every restart (std::mt19937_64).
  int threads = 1;         ///< Flights flown in parallel, in [1, 64]; the result does not
                           ///< depend on it.

  /// Every violated rule as "key: rule" (empty when valid).
  std::vector<std::string> validate() const;
};

/// How bad one flight was for the safe set, judged on the ground truth by FlightMonitor.
struct FlightScore {
  /// max over the barriers that were satisfied once of −min h [m]: > 0 is the depth of the
  /// deepest exit, ≤ 0 the closest approach from inside. A crash does not change it: worseFlight()
  /// ranks crashes first.
  double score_m = -1e9;
  double depth_m = 0.0;  ///< max(0, deepest exit) [m].
  std::string barrier;   ///< Where (the deepest barrier), "" if none was ever satisfied.
  double time_s = 0.0;   ///< When, closed-loop time [s].
  bool crashed = false;
  std::string crash;  ///< Reason, time, place and speed of the crash ("" without one).
};

/// The score of a finished flight.
FlightScore scoreFlight(const FlightSummary& summary);

/// True when `a` is a worse flight than `b`: a crash is worse than any flight without one, however
/// deep that flight left the set; between two crashes, or two flights without one, the one with the
/// larger score_m (the deeper exit, or the closer approach) is worse. A strict weak ordering.
bool worseFlight(const FlightScore& a, const FlightScore& b);

/// One line for people, the crash first: "CRASH: <what, when, where, how fast>; deepest 3.10 cm
/// outside box/x_min at t = 7.20 s" or "3.10 cm outside box/x_min at t = 7.20 s; no crash" (inside
/// when score_m ≤ 0: the closest approach). "no barrier satisfied" when none ever was.
std::string formatFlightScore(const FlightScore& score);

/// One flight of the search: the sticks, the mocap outages and how the sticks are read.
struct FalsifierAttack {
  std::vector<StickSegment> script;
  std::vector<MocapOutage> outages;  ///< In closed-loop time.
  bool wall_relative = false;        ///< Flown as PilotProfile::kWallScript, else kScript.
};

/// `base` flown by the script pilot (kScript, or kWallScript if attack.wall_relative) with the
/// attack's sticks for kPilotFlightStart_s + flight_s of closed loop (the pilot does not land),
/// with its outages added to base's mocap outages. Everything else — vehicle, perturbation, seeds
/// — is base's.
ClosedLoopConfig attackFlight(const ClosedLoopConfig& base, const FalsifierAttack& attack,
                              double flight_s);

/// What falsify() found.
struct FalsifierResult {
  /// Replay with attackFlight(base, worst_attack, flight_s); its outages are the ones switched on.
  FalsifierAttack worst_attack;
  FlightScore worst;
  Eigen::Vector3d worst_position_m = Eigen::Vector3d::Zero();  ///< True position at worst.time_s.
  int flights = 0;                                             ///< Flights flown.
  int restarts = 0;
  /// The worst flight of each restart (worseFlight()); `worst` is the worst of them.
  std::vector<FlightScore> restart_worst;
  /// The first generation of the first restart is bang_bang-like random sticks: its worst flight,
  /// to compare the search with random flights of the same count.
  FlightScore first_generation_worst;
};

/// Searches piecewise-constant stick sequences (roll, pitch, thrust, yaw, and each segment's
/// hold time) and mocap outages (start, duration) for the worst flight in base's safe set: the
/// cross-entropy method on the unit cube of 5·segments + 2·outages coordinates, flights ranked by
/// worseFlight() (crashes first, then the deepest exit), restarted every `generations`
/// generations with a fresh seed (seed, restart). Each restart's first generation is random:
/// bang_bang sticks (drawBangBangSegment(), the hold mapped onto [min_segment_s, max_segment_s])
/// for even members, the same with the yaw stick replaced by ±0.5–1 (a yawing slammer; with
/// wall_relative also full into the wall and along it) for odd ones, yaw clipped to yaw_max,
/// outages uniform on the cube; each later one from independent normals (clipped to the cube)
/// fitted to the previous elite plus the restart's worst, mean and std smoothed. Every flight
/// shares base's simulator seed (the same noise: common random numbers). Deterministic for a seed
/// whatever `threads`. `progress` (optional) is called after every generation with (flights so far,
/// worst so far).
FalsifierResult falsify(const ClosedLoopConfig& base, const FalsifierParams& params,
                        const std::function<void(int, const FlightScore&)>& progress = nullptr);

}  // namespace cbf_teleop
