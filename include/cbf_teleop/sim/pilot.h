// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
#pragma once

#include <array>
#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "cbf_teleop/core/command.h"
#include "cbf_teleop/core/thrust_map.h"

namespace cbf_teleop {

/// Scripted pilots that fly like people with a gamepad, for closed-loop tests (lock-step with a
/// simulator and the rectifier) and for `pilot_node`, which encodes their output as
/// sensor_msgs/Joy. They do not know about the rectifier: flying into walls is the point.
///
/// Every profile follows the same script, with times t relative to the first update() after
/// construction or reset():
///   [0, 1) s       idle: thrust 0, no button;
///   [1, 2.5) s     arming: thrust 0, the arm button pressed for 0.2 s at t = 1 s and t = 2 s;
///   [2.5, 5.5) s   takeoff: from where it stands, climb to flight_height_m along a 2 s
///                  smooth (quintic) height profile, then 1 s to settle, holding x, y; no
///                  stick noise yet (every profile takes off the same careful way);
///   [5.5, duration_s) the profile's flight (below);
///   then landing:  descend at 0.3 m/s to 0.2 m below the height it took off from, dwell 1.5 s,
///                  then thrust 0 and the disarm button held (phase kDone). A rectifier floor
///                  barrier will hold the vehicle at the box floor instead: end closed-loop runs
///                  before duration_s.
/// The emergency button is never pressed.
///
/// How a pilot "thinks": it sees the observation of reaction_time_s ago (a per-profile multiple,
/// see PilotProfile), decides a world-frame acceleration, and turns it into sticks with the
/// small-angle relation of eq. (7) in the yaw-aligned frame (θ = a_x'/g, φ = −a_y'/g; a vector
/// past the tilt limit is scaled down keeping its direction) and into thrust with eq. (13) for
/// F = m̂·(g + a_z), where m̂ is the mass implied by its hover-thrust estimate (off by a seeded
/// error of up to hover_error_fraction). No tilt compensation: like a person, it sinks while it
/// leans hard. Altitude is held with a PID on height (the I term is a person's trim, learnt once
/// off the ground). Where it follows a plan (takeoff, expert), it compares what it sees with the
/// plan of the moment it is looking at and feeds the plan's acceleration of now forward.
/// "Full stick" means the larger of the roll and pitch sticks at exactly ±1 (a square gate: a
/// diagonal push is full on both axes), held without noise.

/// Timing of the common script [s, relative to the first update()].
constexpr double kPilotArmPressTimes_s[2] = {1.0, 2.0};
constexpr double kPilotArmPulse_s = 0.2;      ///< How long each arm press is held [s].
constexpr double kPilotTakeoffStart_s = 2.5;  ///< Thrust leaves 0 [s].
constexpr double kPilotClimb_s = 2.0;         ///< Duration of the climb profile [s].
constexpr double kPilotFlightStart_s = 5.5;   ///< Takeoff + climb + 1 s settling [s].
constexpr double kPilotLandingSpeed_mps = 0.3;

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
  /// [—] Flies PilotParams::script (piecewise-constant sticks, see StickSegment) blind, from the
  /// start of the flight, and starts it over when it ends. What the falsifier's worst flights are
  /// replayed with.
  kScript,
};

/// "wall_pusher", "novice", "circler", "rammer", "expert", "bang_bang", "script" → profile.
/// False (and *profile untouched) for anything else or a null pointer.
bool parsePilotProfile(const std::string& name, PilotProfile* profile);
/// The name parsePilotProfile() accepts; never null.
const char* toString(PilotProfile profile);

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

/// The next bang_bang segment from `rng` (see PilotProfile::kBangBang): five draws, in the order
/// duration, roll, pitch, thrust, yaw, each from the engine's top 53 bits.
StickSegment drawBangBangSegment(std::mt19937_64* rng);

/// The first segments of the bang_bang pilot with this seed, at least total_s long in all
/// (total_s ≥ 0 and finite): what Pilot flies for PilotProfile::kBangBang with that seed.
std::vector<StickSegment> bangBangScript(std::uint64_t seed, double total_s);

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
  /// PilotProfile::kScript only: the sticks it flies from kPilotFlightStart_s on, cyclically;
  /// at least one segment, at most 100,000, each valid. Ignored by the other profiles.
  std::vector<StickSegment> script;

  /// Every violated rule as "key: rule" (empty when valid), all at once; thrust map messages
  /// are prefixed "thrust_map.", scene messages "scene.".
  std::vector<std::string> validate() const;
};

/// A gamepad pilot of a Crazyflie 2.x (0.033 kg, the paper's eq. (13) coefficients, PWM 0..60000)
/// with the xbox360Mapping() full-stick values (30°, 200°/s, 60000 PWM): 50 Hz, 1/32767 steps,
/// 3 % hover error, 0.2 s reaction time, flight height 0.8 m, 120 s, in `scene`.
PilotParams crazyfliePilotParams(PilotProfile profile, const PilotScene& scene, std::uint64_t seed);

/// What a person watching the vehicle sees (the caller passes ground truth or the mocap
/// estimate), world ENU.
struct PilotObservation {
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d velocity_mps = Eigen::Vector3d::Zero();
  double yaw_rad = 0.0;  ///< ψ of eq. (1), REP-103.
};

/// The observation of a vehicle at `position_m` moving at `velocity_mps` (world ENU) with body
/// attitude `orientation` (body → world): its yaw is the ψ of the ZXY Euler angles of eq. (1).
PilotObservation observeVehicle(const Eigen::Vector3d& position_m,
                                const Eigen::Vector3d& velocity_mps,
                                const Eigen::Quaterniond& orientation);

/// Where the pilot is in its script.
enum class PilotPhase { kIdle, kArming, kTakeoff, kFlying, kLanding, kDone };
/// "idle", "arming", "takeoff", "flying", "landing", "done"; never null.
const char* toString(PilotPhase phase);

/// One gamepad sample. The command is in SI units and REP-103 signs (pilot_node encodes it with
/// encodeJoystick() of joystick_map.h), already limited and quantised: |roll|, |pitch| ≤
/// max_tilt_rad, |yaw rate| ≤ max_yaw_rate_radps, thrust in [0, thrust_pwm_max], each an integer
/// multiple of stick_resolution times its full-stick value.
struct PilotOutput {
  CrazyflieCommand command;
  bool arm = false;        ///< Arm button held.
  bool disarm = false;     ///< Disarm button held (only in kDone).
  bool emergency = false;  ///< Never pressed by these profiles.
  PilotPhase phase = PilotPhase::kIdle;
  /// True when this update() produced a new gamepad sample, false when it returned the held one.
  bool new_sample = false;
  /// For logs and tests — what the pilot is doing:
  /// index of the current push/ram in the profile's list (wall_pusher, rammer), else −1;
  int manoeuvre = -1;
  bool pushing = false;  ///< A full-stick push or ram is being held.
  /// While pushing: x, y = world direction of the push (unit, or zero for a pure floor/ceiling
  /// push); z = +1 full thrust, −1 zero thrust, 0 altitude hold. Zero otherwise.
  Eigen::Vector3d push_direction = Eigen::Vector3d::Zero();
  /// Where the pilot wants to be now [m, world]: its home/station point, path reference or
  /// takeoff point.
  Eigen::Vector3d aim_m = Eigen::Vector3d::Zero();
};

/// A scripted gamepad pilot: see PilotProfile and the script above. Deterministic: the same
/// parameters, the same call times and the same observations give bit-identical outputs.
/// No clock, no heap allocation, no exceptions and no I/O in update().
class Pilot {
 public:
  /// Most pushes and rams a profile's list can hold.
  static constexpr int kMaxManoeuvres = 64;
  /// Capacity of the delayed-observation buffer [samples]; validate() requires
  /// 1.5·reaction_time_s·rate_hz < it.
  static constexpr int kHistorySize = 128;

  /// Precondition: params.validate() is empty. With invalid parameters the pilot is inert:
  /// valid() is false and update() returns a zero command with no button pressed.
  explicit Pilot(const PilotParams& params);

  bool valid() const { return valid_; }

  /// Back to the start of the script, re-seeded: the next update() is t = 0 again.
  void reset();

  /// The gamepad at time t_s [s] (any origin; the first call after reset() defines t = 0).
  /// A new sample is taken when t_s reaches the next tick t0 + k/rate_hz (skipped ticks are
  /// caught up on, with this observation); otherwise, or if t_s goes backwards, the held
  /// sample is returned with new_sample = false. A non-finite observation is replaced by the
  /// last finite one (zeros before any). Pass times relative to a recent origin: a large
  /// absolute time (seconds since 1970) loses the tick resolution in a double.
  PilotOutput update(double t_s, const PilotObservation& observation);

  const PilotParams& params() const { return params_; }
  /// The pilot's belief of the hover PWM (the true value times 1 + its seeded error).
  double hoverPwmEstimate() const { return hover_pwm_estimate_; }
  /// Number of pushes/rams in the profile's list (wall_pusher, rammer; 0 for the others).
  int numManoeuvres() const { return num_manoeuvres_; }
  /// Duration of one pass through that list [s] (then it starts over); 0 for the others.
  double manoeuvreCycle_s() const { return cycle_s_; }

 private:
  /// A push or ram: fly gently to home for kTravel_s, then push for push_s.
  struct Manoeuvre {
    Eigen::Vector3d home_m = Eigen::Vector3d::Zero();
    Eigen::Vector2d direction = Eigen::Vector2d::Zero();  ///< Unit, world; zero = vertical only.
    int thrust_mode = 0;                                  ///< −1 zero, 0 hold, +1 full.
    double push_s = 0.0;
  };
  /// Two cascaded first-order lags on white noise; x2 · noise_gain_ has unit variance.
  struct NoiseFilter {
    double x1 = 0.0;
    double x2 = 0.0;
  };
  enum class PathShape { kFigureEight, kCircle, kRoundedRectangle };
  /// A reference point of a path and its first two derivatives with respect to time.
  struct Reference {
    Eigen::Vector2d p = Eigen::Vector2d::Zero();
    Eigen::Vector2d v = Eigen::Vector2d::Zero();
    Eigen::Vector2d a = Eigen::Vector2d::Zero();
  };

  void buildPath();
  void buildManoeuvres();
  void addManoeuvre(const Eigen::Vector3d& home_m, const Eigen::Vector2d& direction,
                    int thrust_mode, double push_s);
  void pathAt(double phi, Eigen::Vector2d* p, Eigen::Vector2d* dp, Eigen::Vector2d* ddp) const;
  double nearestPathParameter(const Eigen::Vector2d& xy) const;
  Eigen::Vector2d stationOnPath(const Eigen::Vector2d& direction) const;
  Reference pathReference(double tau_s, double speed_mps) const;
  Reference expertReference(double tau_s, double speed_mps) const;
  double expertSpeed() const;

  void stepNoise();
  double gaussian();
  double uniform();
  const PilotObservation& delayed() const;

  void computeSample(double t_s);
  void flyProfile(double tau_s, const PilotObservation& seen);
  void flyManoeuvres(double tau_s, const PilotObservation& seen);
  void flyPath(double tau_s, const PilotObservation& seen);
  void flyCircler(double tau_s, const PilotObservation& seen);
  void flySticks(double tau_s);
  Eigen::Vector2d gentleTo(const Eigen::Vector2d& target_xy, const PilotObservation& seen) const;
  double altitudeAcceleration(double z_ref_m, double vz_ref_mps, double az_ff_mps2,
                              const PilotObservation& seen, bool integrate);
  Eigen::Vector2d novicePanic(const PilotObservation& seen) const;
  void setSticksFromAcceleration(const Eigen::Vector2d& a_xy_mps2, double yaw_rad);
  void setFullStick(const Eigen::Vector2d& direction, double yaw_rad);
  void setThrustFromAcceleration(double az_mps2);
  void finishSample();

  PilotParams params_;
  bool valid_ = false;
  double dt_s_ = 0.0;
  int delay_samples_ = 0;
  double hover_pwm_estimate_ = 0.0;
  double mass_estimate_kg_ = 0.0;
  double flight_height_m_ = 0.0;  ///< Profile flight height (rammer: the ram height).

  // Per-profile gains and amounts, set in the constructor.
  double alt_kp_ = 0.0, alt_kd_ = 0.0, alt_ki_ = 0.0;
  double stick_noise_ = 0.0, thrust_noise_ = 0.0, yaw_noise_ = 0.0;

  // Random state.
  std::mt19937_64 rng_;
  bool has_spare_ = false;
  double spare_ = 0.0;
  NoiseFilter noise_roll_, noise_pitch_, noise_yaw_, noise_thrust_;
  double noise_a_ = 0.0;     ///< Per-sample pole of the noise filters.
  double noise_gain_ = 0.0;  ///< Makes their output unit-variance.
  double circler_speed_mps_ = 0.0, circler_direction_ = 1.0;
  double circler_gain_ = 1.0, circler_lean_ = 1.0;
  /// bang_bang: its own stream, so its sticks do not depend on the noise draws.
  std::mt19937_64 segment_rng_;
  StickSegment segment_;           ///< bang_bang, script: the segment being flown.
  std::size_t segment_index_ = 0;  ///< script: index of segment_ in params_.script.
  double segment_end_s_ = 0.0;     ///< Flight time at which segment_ ends [s].

  // Script state.
  bool started_ = false;
  double t0_s_ = 0.0;
  std::int64_t last_tick_ = -1;
  std::array<PilotObservation, kHistorySize> history_{};
  int history_head_ = 0;  ///< Index of the newest sample.
  PilotObservation last_finite_;
  bool takeoff_latched_ = false;
  Eigen::Vector3d takeoff_point_m_ = Eigen::Vector3d::Zero();
  bool flight_latched_ = false;
  Eigen::Vector2d flight_start_xy_ = Eigen::Vector2d::Zero();
  double path_phi0_ = 0.0;
  double approach_s_ = 0.0;
  Eigen::Vector2d approach_end_xy_ = Eigen::Vector2d::Zero();
  bool landing_latched_ = false;
  Eigen::Vector3d landing_start_m_ = Eigen::Vector3d::Zero();
  double altitude_integral_m_s_ = 0.0;

  // Geometry.
  PathShape path_shape_ = PathShape::kCircle;
  Eigen::Vector2d path_center_ = Eigen::Vector2d::Zero();
  double path_a_m_ = 0.0, path_b_m_ = 0.0;  ///< Half sizes (figure-eight, rounded rectangle).
  double path_radius_m_ = 0.0;              ///< Circle radius or corner radius.
  double path_period_ = 0.0;                ///< Period of the path parameter.
  double path_max_rate_ = 1.0;              ///< max |dp/dφ| [m per unit of φ].
  Eigen::Vector2d circle_center_ = Eigen::Vector2d::Zero();  ///< The circler's circle.
  double circle_radius_m_ = 0.0;
  std::array<Manoeuvre, kMaxManoeuvres> manoeuvres_{};
  int num_manoeuvres_ = 0;
  double cycle_s_ = 0.0;

  // The sample being built and the held one.
  // Normalised sticks of the sample being built: roll, pitch, yaw in [−1, 1], thrust in [0, 1].
  double stick_roll_ = 0.0, stick_pitch_ = 0.0, stick_yaw_ = 0.0, stick_thrust_ = 0.0;
  /// Add stick noise: only in flight and landing; roll/pitch noise is dropped during pushes.
  bool stick_noise_on_ = false;
  PilotOutput output_;
};

}  // namespace cbf_teleop
