// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
#pragma once

#include <cstdint>
#include <random>

#include <Eigen/Core>

#include "cbf_teleop/sim/pilot_params.h"

// The yawing slammer's decisions (PilotProfile::kYawingSlammer): where it pushes, how it yaws and
// what it does with the thrust, sample by sample. Pilot turns them into sticks.

namespace cbf_teleop {

/// What the yawing slammer wants at one gamepad sample.
struct SlammerDecision {
  /// World xy: full stick along it (a square gate: the larger stick at ±1); zero: sticks centred.
  Eigen::Vector2d direction = Eigen::Vector2d::Zero();
  double yaw_stick = 0.0;  ///< In [−1, 1].
  int thrust_mode = 0;     ///< −1 zero thrust, 0 hold height_m, +1 full thrust.
  double height_m = 0.0;   ///< The height it holds in thrust mode 0 [m].
  bool sliding = false;    ///< Pressed against a wall (or two, in a corner) and sliding along it.
  Eigen::Vector2d target_xy_m = Eigen::Vector2d::Zero();  ///< The point it is heading for.
  int attack = 0;                                         ///< Which attack, counting from 0.
};

/// Bounds of the yawing slammer's yaw stick: ±100–200 °/s with the Crazyflie's 200 °/s at full.
constexpr double kSlammerMinYawStick = 0.5;
constexpr double kSlammerMaxYawStick = 1.0;

/// A pilot who slams the sticks against the walls while yawing hard. Attacks of 2–5 s in turn
/// (seeded): each picks a point of the boundary (box and obstacle scene: a face, anywhere along
/// it, or a corner of the box, 10 % of its half size past it; obstacle scene: half of the time a
/// face of the obstacle instead; tube: the outer or the inner wall at any azimuth, 0.1 m past it)
/// and flies at it at full stick until the nearest wall is within 0.2 m, then slides: full stick
/// into that wall and along it (into both walls of a corner), the slide's direction reversed every
/// 0.4–1.2 s (in the tube it hugs the wall: into it at 0.7 of the along component). All the while
/// the yaw stick is ±0.5–1, its sign reversed every 0.3–1.5 s; the thrust holds a height anywhere
/// between 3 cm above the floor and 3 cm below the ceiling (60 % of the time, 0.5–2 s at a time)
/// or is full (20 %) or zero (20 %) for 0.2–0.6 s. Sees the vehicle as the Pilot shows it
/// (delayed); every draw from its own stream, seeded (uniform01()). No allocation.
class YawingSlammer {
 public:
  YawingSlammer() = default;
  /// Precondition: the scene passes PilotParams::validate().
  YawingSlammer(const PilotScene& scene, std::uint64_t seed);

  /// The decision at flight time tau_s [s] (from 0, non-decreasing) for a vehicle seen at `seen`.
  SlammerDecision next(double tau_s, const Eigen::Vector2d& seen_xy_m);

 private:
  void pickAttack(double tau_s);
  double uniform();
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }

  PilotScene scene_;
  std::mt19937_64 rng_;
  int attack_ = -1;
  double attack_end_s_ = 0.0;
  double slide_flip_s_ = 0.0;
  double yaw_flip_s_ = 0.0;
  double thrust_end_s_ = 0.0;
  Eigen::Vector2d target_xy_m_ = Eigen::Vector2d::Zero();
  bool sliding_ = false;
  double slide_sign_ = 1.0;
  double yaw_stick_ = 0.0;
  int thrust_mode_ = 0;
  double height_m_ = 0.0;
};

}  // namespace cbf_teleop
