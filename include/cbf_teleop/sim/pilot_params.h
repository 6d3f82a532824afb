// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "cbf_teleop/core/thrust_map.h"
#include "cbf_teleop/sim/stick_script.h"

// What a scripted pilot is told (see pilot.h): its profile, the scene it aims at, the timing of
// the script every profile follows, and every parameter with its rules.

namespace cbf_teleop {

/// Timing of the common script [s, relative to the first update()].
constexpr double kPilotArmPressTimes_s[2] = {1.0, 2.0};
constexpr double kPilotArmPulse_s = 0.2;      ///< How long each arm press is held [s].
constexpr double kPilotTakeoffStart_s = 2.5;  ///< Thrust leaves 0 [s].
constexpr double kPilotClimb_s = 2.0;         ///< Duration of the climb profile [s].
constexpr double kPilotFlightStart_s = 5.5;   ///< Takeoff + climb + 1 s settling [s].
constexpr double kPilotLandingSpeed_mps = 0.3;

/// Capacity of a pilot's delayed-observation buffer [samples]: PilotParams::validate() requires
/// 1.5·reaction_time_s·rate_hz < it − 1.
constexpr int kPilotHistorySize = 128;

/// Scripted pilot behaviours. Reaction time = PilotParams::reaction_time_s times the factor in
/// brackets.
enum class PilotProfile {
  /// [1×] Full stick into every face and corner of the safe set in turn, each held 3 s, with a
  /// 4 s gentle return to a home point before each push: box: the 4 faces and 4 corners
  /// (diagonal, full on both axes) from the centre; tube: radially out and in at 8 azimuths
  /// from the mid-radius; obstacle scene: out towards the walls and in towards the obstacle
  /// from 8 points around it. The first round holds altitude, then floor (thrust 0 for 0.7 s)
  /// and ceiling (full thrust for 0.7 s); the second round repeats the horizontal pushes at
  /// full thrust, the third at zero thrust. Then it starts over.
  kWallPusher,
  /// [1.5×] Loosely follows (no feed-forward, weak PD) a target moving at 0.3 m/s along the
  /// expert's path, with band-limited random sticks (second-order low-pass of white noise,
  /// 0.7 Hz; std 0.1 of full stick on roll and pitch, 0.1 on yaw, 0.01 on thrust), a sloppy
  /// altitude hold, a weak correction of the heading it sees, and overcorrection near walls:
  /// within 0.3 m of a horizontal boundary (tube: a quarter of the annulus width) a stiff
  /// one-sided PD on its long-delayed view yanks it away and past. On the unconstrained plant it
  /// leaves the box by up to ~0.7 m and sinks or climbs by up to ~0.4 m, but does not run away.
  kNovice,
  /// [1×] Laps at radius 0.7 m about the tube centre (the box centre in the box and obstacle
  /// scenes) at a seeded speed in [0.8, 1.5] m/s and direction, reached in 4 s, with imperfect
  /// tracking: seeded gain error (×0.7–1.3), under- or over-leaning into the turn (×0.7–1.1),
  /// stick noise. It hits the tube walls sometimes.
  kCircler,
  /// [1×] Rams the keep-out region at full stick from 8 directions in turn (held 2.5 s, after a
  /// 4 s gentle return to a station): obstacle scene: the obstacle, from 8 points around it, at
  /// the height of the obstacle's part inside the box; tube: the inner cylinder; box: each face
  /// and corner from a run-up station halfway to the opposite side.
  kRammer,
  /// [0.5×] Smooth, slow flight well inside on its own, with a stiff altitude hold and tiny
  /// stick noise, tracking a reference with feed-forward (speed ≤ 0.3 m/s, 0.2 m/s in the
  /// obstacle scene; acceleration ≤ 0.2 m/s²), reached from rest over 4 s after a straight
  /// minimum-jerk flight to the nearest point of its path (start it on or near the path): box: a
  /// figure-eight (±0.55·half-width in x, ±0.35·half-width in y: ≥ 0.45 m from the paper's
  /// walls); tube: the mid-radius circle (0.1 m from either wall of the paper's 0.2 m annulus);
  /// obstacle scene: a rounded rectangle (corner radius ≤ 0.3 m) around the obstacle that
  /// splits each gap between wall and clearance surface wall : obstacle = 0.25 : 0.35 (paper:
  /// 0.27/0.38 m in x, 0.23/0.32 m in y — the 0.55 m y gap cannot give 0.25 and 0.35 m). The
  /// paper's box is 0.4 m tall: the vertical margin is 0.2 m at best (~0.18 m flown).
  kExpert,
  /// [—] The new user who slams the sticks: blind to the vehicle, a seeded sequence of
  /// segments, each held for a duration uniform in [0.3, 2] s, in which roll and pitch are each
  /// independently full stick −1, 0 or +1 (so a third of the pushes are on one axis and four
  /// ninths full diagonals), thrust is uniform anywhere in [0, 1] of full stick and yaw is −50 %,
  /// 0 or +50 % of full yaw rate; no noise. The sequence is bangBangScript(seed, ·): a script
  /// pilot flying that script flies the same sticks.
  kBangBang,
  /// [0.5×] The expert's path and speed flown the way a person flies a position task (the
  /// crossover model of human pilots, McRuer): on a view delayed by its reaction time and blurred
  /// by perception noise (band-limited, 0.7 Hz; 1 cm of position and 3 cm/s of velocity, std per
  /// axis), the expert's PD with the plan's feed-forward (crossing over near 3 rad/s) and an
  /// integral of the position error — the trim a person learns — that takes out a steady drift
  /// (trim, wind, a vehicle heavier or lighter than its hover guess), bounded at 1 m/s², its time
  /// Kp/Ki 2 s. The expert's altitude hold, heading held (yaw stick at 0), tiny stick noise.
  kTrimmingExpert,
  /// [1×] The stick slammer who yaws (YawingSlammer, yawing_slammer.h): flies at a wall, a corner
  /// or the tube's wall at full stick and slides along it, full stick into it, the slide reversed
  /// every 0.4–1.2 s, with the yaw stick at ±0.5–1 (±100–200 °/s) all the while and the thrust
  /// held,
  /// full or cut. Sees the vehicle delayed; no noise; seeded.
  kYawingSlammer,
  /// [1×] Flies PilotParams::script like kScript, but reads each segment's roll and pitch in the
  /// frame of the wall nearest to what it sees (nearestSceneWall()): roll = into that wall (+1:
  /// full stick through it), pitch = along it (+1: counter-clockwise seen from above, the wall's
  /// inward normal turned by −90°); the larger of the two is the stick's deflection (a square
  /// gate). Yaw and thrust as in kScript. A stick script that slides along whatever wall it comes
  /// to: the falsifier's yawing slammer.
  kWallScript,
  /// [—] Flies PilotParams::script (piecewise-constant sticks, see StickSegment) blind, from the
  /// start of the flight, and starts it over when it ends. What the falsifier's worst flights are
  /// replayed with.
  kScript,
};

/// "wall_pusher", "novice", "circler", "rammer", "expert", "bang_bang", "trimming_expert",
/// "yawing_slammer", "wall_script", "script" → profile.
/// False (and *profile untouched) for anything else or a null pointer.
bool parsePilotProfile(const std::string& name, PilotProfile* profile);
/// The name parsePilotProfile() accepts; never null.
const char* toString(PilotProfile profile);
/// True for the profiles that fly PilotParams::script: kScript and kWallScript.
bool usesScript(PilotProfile profile);

/// Which of the paper's scenarios the pilot aims at.
enum class PilotSceneKind {
  kBox,       ///< Virtual box, eq. (14).
  kTube,      ///< Virtual tube, eq. (17).
  kObstacle,  ///< A physical box inside the virtual box, eq. (20).
};

/// "box", "tube", "obstacle" → kind. False (and *kind untouched) otherwise.
bool parsePilotSceneKind(const std::string& name, PilotSceneKind* kind);
/// The name parsePilotSceneKind() accepts; never null.
const char* toString(PilotSceneKind kind);

/// The geometry the pilot aims at (what a person sees of the scenario), world ENU [m]. It need
/// not equal the rectifier's constraints; normally it does.
struct PilotScene {
  PilotSceneKind kind = PilotSceneKind::kBox;
  /// kBox, kObstacle: the virtual box. kTube: only the z components are used (floor, ceiling),
  /// but the box must still be valid.
  Eigen::Vector3d box_min_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d box_max_m = Eigen::Vector3d::Zero();
  /// kTube: the annulus inner_radius ≤ ρ ≤ outer_radius about a vertical axis through
  /// tube_center_xy_m.
  Eigen::Vector2d tube_center_xy_m = Eigen::Vector2d::Zero();
  double tube_inner_radius_m = 0.0;
  double tube_outer_radius_m = 0.0;
  /// kObstacle: the physical box (centre, half extents > 0) and the clearance the rectifier
  /// keeps from its faces (the clearance surface lies within the box grown by it on every axis).
  Eigen::Vector3d obstacle_center_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d obstacle_half_extents_m = Eigen::Vector3d::Zero();
  double obstacle_clearance_m = 0.0;
};

/// The paper's scenarios: box x, y ∈ [−1, 1], z ∈ [0.6, 1.0]; tube 0.6 ≤ ρ ≤ 0.8 about the z
/// axis with the same z bounds; obstacle (0.1, 0.2, 0.4) m half extents centred at (0, 0, 0.4)
/// with 0.25 m clearance, inside the box (as test/support/scenarios.h reads eq. (20)).
PilotScene paperPilotScene(PilotSceneKind kind);

/// Every parameter of a Pilot. Physical fields default to 0 (invalid); start from
/// crazyfliePilotParams() or set every field.
struct PilotParams {
  PilotProfile profile = PilotProfile::kExpert;
  std::uint64_t seed = 0;  ///< Seeds every random choice (std::mt19937_64). No clock is read.
  /// Gamepad sample rate [Hz], in (0, 1000]: the output changes only at t0 + k/rate_hz
  /// (sample and hold).
  double rate_hz = 0.0;
  /// Quantisation step of the normalised sticks (roll/max_tilt_rad, pitch/max_tilt_rad,
  /// yaw rate/max_yaw_rate_radps, thrust/thrust_pwm_max), in (0, 0.1]; a gamepad: 1/32767.
  double stick_resolution = 0.0;
  double max_tilt_rad = 0.0;        ///< Roll and pitch at full stick [rad], in (0, 60°].
  double max_yaw_rate_radps = 0.0;  ///< Yaw rate at full stick [rad/s], in (0, 2π].
  double thrust_pwm_max = 0.0;      ///< Thrust at full stick [PWM], in (0, thrust_map.pwm_max].
  /// Set the three full-stick values equal to the joystick mapping's, so that the quantised
  /// output encodes to whole gamepad steps.

  double mass_kg = 0.0;        ///< Vehicle mass the pilot's hover estimate starts from, > 0.
  ThrustMapParams thrust_map;  ///< eq. (13); must validate. Hover must need < thrust_pwm_max.
  /// The pilot's hover PWM is the true one × (1 + e), e uniform in ±this, seeded; in [0, 0.2].
  double hover_error_fraction = 0.0;
  /// Base reaction time [s], in [0, 0.5]: the pilot acts on what it saw this long ago (scaled
  /// per profile, see PilotProfile, and rounded to whole samples).
  double reaction_time_s = 0.0;

  PilotScene scene;
  /// Height of the takeoff and of the flight [m]; inside (box_min_m.z, box_max_m.z).
  double flight_height_m = 0.0;
  /// Landing starts this long after the first update [s]; ≥ kPilotFlightStart_s, may be +∞.
  double duration_s = 0.0;
  /// PilotProfile::kScript and kWallScript only: the sticks it flies from kPilotFlightStart_s on,
  /// cyclically; at least one segment, at most 100,000, each valid. Ignored by the other profiles.
  std::vector<StickSegment> script;

  /// Every violated rule as "key: rule" (empty when valid), all at once; thrust map messages
  /// are prefixed "thrust_map.", scene messages "scene.".
  std::vector<std::string> validate() const;
};

/// A gamepad pilot of a Crazyflie 2.x (0.033 kg, the paper's eq. (13) coefficients, PWM 0..60000)
/// with the xbox360Mapping() full-stick values (30°, 200°/s, 60000 PWM): 50 Hz, 1/32767 steps,
/// 3 % hover error, 0.2 s reaction time, flight height 0.8 m, 120 s, in `scene`.
PilotParams crazyfliePilotParams(PilotProfile profile, const PilotScene& scene, std::uint64_t seed);

}  // namespace cbf_teleop
