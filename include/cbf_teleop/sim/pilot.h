// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
#pragma once

#include <array>
#include <cstdint>
#include <random>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "cbf_teleop/core/command.h"
#include "cbf_teleop/sim/pilot_params.h"
#include "cbf_teleop/sim/pilot_path.h"
#include "cbf_teleop/sim/stick_script.h"
#include "cbf_teleop/sim/yawing_slammer.h"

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
  /// index of the current push/ram in the profile's list (wall_pusher, rammer), of the attack
  /// (yawing_slammer, from 0), else −1;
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
  /// Capacity of the delayed-observation buffer [samples] (see kPilotHistorySize).
  static constexpr int kHistorySize = kPilotHistorySize;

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

  void buildManoeuvres();
  void addManoeuvre(const Eigen::Vector3d& home_m, const Eigen::Vector2d& direction,
                    int thrust_mode, double push_s);
  PathReference pathReference(double tau_s, double speed_mps) const;
  PathReference expertReference(double tau_s, double speed_mps) const;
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
  void flyYawingSlammer(double tau_s, const PilotObservation& seen);
  /// wall_script: turns the segment's sticks (roll = into, pitch = along) into the sticks that
  /// push that way against the wall nearest to `seen`.
  void alongTheNearestWall(const PilotObservation& seen);
  /// The trimming expert's view: `seen` blurred by its perception noise.
  PilotObservation perceived(const PilotObservation& seen) const;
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
  /// trimming_expert: perception noise of x, y and vx, vy (drawn after the stick noise, only for
  /// that profile, so every other profile's stream is what it was).
  NoiseFilter noise_x_, noise_y_, noise_vx_, noise_vy_;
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
  Eigen::Vector2d position_integral_m_s_ = Eigen::Vector2d::Zero();  ///< trimming_expert's trim.
  YawingSlammer slammer_;  ///< yawing_slammer's decisions.

  // Geometry.
  PilotPath path_;  ///< The expert's and the novice's path.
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
