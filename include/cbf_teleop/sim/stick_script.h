// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
#pragma once

#include <cstdint>
#include <random>
#include <string>
#include <vector>

// Stick scripts: piecewise-constant sticks that a pilot flies blind (PilotProfile::kScript, the
// falsifier's flights), and the bang_bang pilot's seeded draw of them.

namespace cbf_teleop {

/// One piece of a piecewise-constant stick sequence (profiles bang_bang and script), in
/// normalised sticks: roll = roll_rad / max_tilt_rad, pitch = pitch_rad / max_tilt_rad (REP-103
/// signs: +roll banks right, towards body −y; +pitch noses down, towards body +x), yaw =
/// yaw_rate / max_yaw_rate_radps, thrust = thrust_pwm / thrust_pwm_max.
struct StickSegment {
  double duration_s = 0.0;  ///< How long the sticks are held [s], in (0, 60].
  double roll = 0.0;        ///< In [−1, 1].
  double pitch = 0.0;       ///< In [−1, 1].
  double yaw = 0.0;         ///< In [−1, 1].
  double thrust = 0.0;      ///< In [0, 1].

  /// Every violated rule as "key: rule" (empty when valid).
  std::vector<std::string> validate() const;
};

/// Bounds of the bang_bang pilot's hold time [s] and yaw stick.
constexpr double kBangBangMinHold_s = 0.3;
constexpr double kBangBangMaxHold_s = 2.0;
constexpr double kBangBangYawStick = 0.5;

/// The seed of the bang_bang pilot's own stream for a pilot seeded `seed` (apart from its noise
/// stream, so its sticks do not depend on the noise draws).
std::uint64_t bangBangSeed(std::uint64_t seed);

/// The next bang_bang segment from `rng` (see PilotProfile::kBangBang): five draws, in the order
/// duration, roll, pitch, thrust, yaw, each uniform01().
StickSegment drawBangBangSegment(std::mt19937_64* rng);

/// The first segments of the bang_bang pilot with this seed, at least total_s long in all
/// (total_s ≥ 0 and finite): what Pilot flies for PilotProfile::kBangBang with that seed.
std::vector<StickSegment> bangBangScript(std::uint64_t seed, double total_s);

}  // namespace cbf_teleop
