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

/// Gains of the simulated onboard attitude controller, shaped like the Crazyflie firmware's PID
/// controller in attitude mode (firmware `attitude_pid_controller.c`), in SI units: angles in
/// rad, rates in rad/s, outputs in PWM units. The firmware's gains with PWM outputs are per
/// degree; multiply them by 180/π to get these (e.g. rate kp 250 PWM/(deg/s) = 14324 PWM·s/rad);
/// the angle gains (rate out, angle in) are the same in both unit systems.
///
/// Roll and pitch (same gains for both):
///   angle PI:  ω_des = kp·e_angle + ki·∫e_angle        (|∫e_angle| ≤ angle_integral_limit)
///   rate PID:  u = kp·e_rate + ki·∫e_rate + kd·ė_rate    (|∫e_rate| ≤ rate_integral_limit)
/// Yaw: the rate PI only, on the commanded yaw rate (the pilot's yaw rate goes straight to the
/// rate loop). Every output u is clamped to ±output_limit_pwm (the firmware's int16 saturation)
/// and mixed in PWM space (see QuadrotorSim).
struct AttitudeControllerGains {
  double angle_kp_per_s = 0.0;               ///< Desired rate per angle error [1/s].
  double angle_ki_per_s2 = 0.0;              ///< [1/s²].
  double angle_integral_limit_rad_s = 0.0;   ///< Bound on ∫e_angle dt [rad·s].
  double rate_kp_pwm_s_per_rad = 0.0;        ///< [PWM per rad/s].
  double rate_ki_pwm_per_rad = 0.0;          ///< [PWM per rad].
  double rate_kd_pwm_s2_per_rad = 0.0;       ///< [PWM per rad/s²].
  double rate_integral_limit_rad = 0.0;      ///< Bound on ∫e_rate dt [rad].
  double yaw_rate_kp_pwm_s_per_rad = 0.0;    ///< [PWM per rad/s].
  double yaw_rate_ki_pwm_per_rad = 0.0;      ///< [PWM per rad].
  double yaw_rate_integral_limit_rad = 0.0;  ///< Bound on ∫e_yaw_rate dt [rad].
  double output_limit_pwm = 0.0;             ///< Clamp on each axis output [PWM], firmware 32767.
};

/// A physical obstacle: an axis-aligned box in the world frame (the obstacle scenario's real box,
/// not its super-ellipsoid safety surface).
struct ObstacleBox {
  Eigen::Vector3d center_m = Eigen::Vector3d::Zero();        ///< World ENU [m].
  Eigen::Vector3d half_extents_m = Eigen::Vector3d::Zero();  ///< Half side lengths [m], > 0.
};

/// A window of simulation time in which motion capture loses the vehicle (markers occluded,
/// the tracker's rigid body lost): every pose captured in [start_s, start_s + duration_s) is
/// lost. A burst of dropouts at a chosen moment, unlike mocap_dropout_fraction's independent
/// losses.
struct MocapOutage {
  double start_s = 0.0;     ///< Simulation time [s], finite.
  double duration_s = 0.0;  ///< [s], in (0, 600].

  /// Every violated rule as "key: rule" (empty when valid).
  std::vector<std::string> validate() const;
};

/// Every parameter of QuadrotorSim. Plain struct: physical fields default to 0 (invalid) on
/// purpose; start from crazyflie2SimParams() or load every field. World frame ENU (REP-103),
/// body frame FLU (x forward, y left, z up), SI units.
struct QuadrotorSimParams {
  // --- Rigid body, eq. (2)–(5) ---
  double mass_kg = 0.0;                                          ///< m, > 0.
  Eigen::Vector3d inertia_diag_kg_m2 = Eigen::Vector3d::Zero();  ///< diag(J) in body axes, > 0.
  double gravity_mps2 = 0.0;  ///< g ≥ 0; 0 gives free space (for rigid-body tests).
  /// Linear drag in body axes: F_drag = −R·diag(d)·Rᵀ·v [N], d ≥ 0 [N per m/s]. 0 = no drag.
  Eigen::Vector3d body_linear_drag_n_per_mps = Eigen::Vector3d::Zero();

  // --- Rotors: four, "x" configuration ---
  /// Centre of mass to each rotor axis [m], > 0. Rotors sit at ±arm/√2 on both body axes.
  double arm_length_m = 0.0;
  /// Eq. (13) per rotor; num_rotors must be 4. Only c2, c1, c0 are used by the motors (each
  /// motor's PWM is clamped to 0..65535, the firmware's range); pwm_min/pwm_max must still
  /// validate.
  ThrustMapParams thrust_map;
  /// Reaction (drag) torque of a rotor per unit of its thrust [m]: |τ_i| = κ·F_i, κ ≥ 0.
  double torque_to_thrust_ratio_m = 0.0;
  /// First-order lag of each rotor's thrust towards eq. (13) of its PWM [s]: τ·Ḟ_i = F_i* − F_i.
  /// ≥ physics_step_s.
  double motor_time_constant_s = 0.0;
  /// Misalignment of the thrust axis in the body frame that mocap sees (markers or motors
  /// mounted askew): roll, pitch [rad] about body x, y, each in [−10°, 10°]. The rotors push
  /// along rotationZxy(roll, pitch, 0)·e₃ in body axes, so a vehicle the attitude loop holds
  /// level drifts at g·tan of the tilt (a trim error). 0 = aligned.
  Eigen::Vector2d thrust_axis_tilt_rad = Eigen::Vector2d::Zero();

  // --- Integration and controller timing ---
  double physics_step_s = 0.0;      ///< Fixed RK4 step [s], in (0, 0.01].
  double controller_rate_hz = 0.0;  ///< Attitude loop rate; its period a multiple of the step.
  AttitudeControllerGains attitude_gains;

  // --- Firmware command semantics (see QuadrotorSim::setCommand) ---
  double thrust_deadband_pwm = 0.0;      ///< Thrust below this counts as 0 [PWM], in [0, 65535].
  double command_level_timeout_s = 0.0;  ///< No command for longer → level out [s], > 0.
  double command_stop_timeout_s = 0.0;   ///< No command for longer → motors stop [s], > level.

  // --- Room, floor and crashes ---
  /// The room box [m]: walls at x, y = min/max, ceiling at z = max.z. The floor is the plane
  /// z = room_min_m.z; the vehicle's centre rests on it.
  Eigen::Vector3d room_min_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d room_max_m = Eigen::Vector3d::Zero();
  /// The vehicle is a sphere of this radius [m] for walls, ceiling and obstacles, ≥ 0.
  double collision_radius_m = 0.0;
  double floor_crash_speed_mps = 0.0;  ///< Touchdown descent speed above this is a crash, > 0.
  double floor_crash_tilt_rad = 0.0;   ///< Touchdown tilt above this is a crash, in (0, π].
  std::vector<ObstacleBox> obstacles;  ///< Physical boxes; touching one is a crash.

  // --- Wind: world-frame force, Ornstein–Uhlenbeck gusts about a mean ---
  bool wind_enabled = false;
  Eigen::Vector3d wind_mean_force_n = Eigen::Vector3d::Zero();  ///< [N], world frame.
  double wind_gust_std_n = 0.0;          ///< Stationary std of each gust component [N], ≥ 0.
  double wind_correlation_time_s = 0.0;  ///< OU correlation time [s], > 0 when enabled.

  // --- Motion capture ---
  double mocap_rate_hz = 0.0;    ///< Sample rate; its period a multiple of the physics step.
  double mocap_latency_s = 0.0;  ///< Sample taken at t is delivered at t + latency, ≥ 0.
  double mocap_position_noise_std_m = 0.0;       ///< Gaussian, per axis, ≥ 0.
  double mocap_orientation_noise_std_rad = 0.0;  ///< Gaussian rotation vector, per axis, ≥ 0.
  /// Each sample is lost (never delivered) with this probability, in [0, 0.9]; from its own
  /// random stream, so the noise of the delivered samples does not change. 0 = none.
  double mocap_dropout_fraction = 0.0;
  /// Outages (see MocapOutage), in any order, overlapping or not; at most kMaxMocapOutages.
  /// Empty = none. They do not change the noise or the dropouts of the other poses.
  std::vector<MocapOutage> mocap_outages;

  /// Seed of every random process (wind, mocap noise). Same seed + same calls → bit-identical.
  std::uint64_t seed = 0;

  /// Every rule this struct breaks, as "field: rule" messages (empty when valid). Pure.
  std::vector<std::string> validate() const;
};

/// Crazyflie 2.x defaults: mass 0.033 kg (with mocap markers), J = diag(1.66e-5, 1.67e-5,
/// 2.93e-5) kg·m² (Förster 2015), arm 0.046 m, eq. (13) coefficients of the paper, PWM 0..60000
/// for cmd_vel, κ = 0.006 m, motor lag 0.03 s, 1 ms RK4 step, 500 Hz attitude loop tuned to
/// reach 63 % of an attitude step in about 0.15 s, firmware timeouts 0.5 s / 2 s and deadband
/// 1000 PWM, room x, y ∈ [−2.5, 2.5] m, z ∈ [0, 3] m, collision radius 0.07 m (rotor tips),
/// floor crash at > 0.5 m/s or > 45°, no obstacles, no wind, no drag, mocap 100 Hz with 10 ms
/// latency, 1 mm and 0.003 rad noise, seed 1.
QuadrotorSimParams crazyflie2SimParams();

/// The attitude-loop gains of `gains` retuned so that the closed attitude loop responds
/// `time_scale` times slower (> 1) or faster (< 1): angle and rate kp divided by the scale, their
/// ki by its square, the angle-integral bound multiplied by it, the rate kd and the yaw loop
/// unchanged. On a rigid body without motor lag and saturation this stretches every attitude
/// response in time exactly by time_scale; with the Crazyflie's 30 ms motor lag the 63 % time of
/// a 20° step changes by the scale to within 5 % for scales in [0.7, 1.3] (test_perturbation).
/// Precondition: time_scale > 0 and finite.
AttitudeControllerGains scaleAttitudeResponse(const AttitudeControllerGains& gains,
                                              double time_scale);

/// Exact (ground-truth) state of the simulated vehicle.
struct QuadrotorState {
  double time_s = 0.0;
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();    ///< r, centre of mass, world ENU.
  Eigen::Vector3d velocity_mps = Eigen::Vector3d::Zero();  ///< v = ṙ, world ENU.
  /// W_R_B as a unit quaternion (body FLU → world ENU); R of eq. (1).
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();
  Eigen::Vector3d body_rate_radps = Eigen::Vector3d::Zero();  ///< Ω in body axes, eq. (4)/(5).
  /// Rotor thrusts F_i [N] (after the motor lag), rotors 1..4 = front-right, back-right,
  /// back-left, front-left.
  Eigen::Vector4d motor_thrust_n = Eigen::Vector4d::Zero();
  Eigen::Vector4d motor_pwm = Eigen::Vector4d::Zero();     ///< Mixer output per rotor [PWM].
  Eigen::Vector3d wind_force_n = Eigen::Vector3d::Zero();  ///< Current wind force, world [N].
  /// The setpoint the attitude controller is tracking after the command rules (lock, deadband,
  /// timeouts) were applied.
  CrazyflieCommand setpoint;
  bool thrust_locked = true;    ///< No zero-thrust command seen since reset: commands ignored.
  bool levelled_out = false;    ///< Command older than command_level_timeout_s.
  bool stopped = false;         ///< Command older than command_stop_timeout_s: motors off.
  bool motors_running = false;  ///< Any rotor PWM > 0 (the vehicle is "armed" and spinning).
  bool on_floor = false;        ///< Resting on the floor (contact holds it).
  bool crashed = false;         ///< See QuadrotorSim::crash().
};

/// Why the vehicle crashed.
enum class CrashReason {
  kNone,
  kFloorImpactSpeed,  ///< Touched the floor descending faster than floor_crash_speed_mps.
  kFloorImpactTilt,   ///< Touched the floor tilted more than floor_crash_tilt_rad.
  kWall,              ///< Collision sphere reached a wall (x or y bound of the room).
  kCeiling,           ///< Collision sphere reached the ceiling.
  kObstacle,          ///< Collision sphere touched an obstacle box.
};

/// A short static description of a crash reason ("floor impact too fast", …); never null.
const char* crashReasonName(CrashReason reason);

/// What happened at the crash (all zero while crashed is false).
struct CrashReport {
  bool crashed = false;
  CrashReason reason = CrashReason::kNone;
  int obstacle_index = -1;  ///< Index into params.obstacles for kObstacle, else −1.
  double time_s = 0.0;      ///< Simulation time of the step that detected it [s].
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();    ///< World [m].
  Eigen::Vector3d velocity_mps = Eigen::Vector3d::Zero();  ///< World, at impact [m/s].
  double speed_mps = 0.0;                                  ///< ‖velocity‖ at impact [m/s].
};

/// One motion-capture pose as the mocap system delivers it.
struct MocapSample {
  double sample_time_s = 0.0;    ///< When the pose was true [s].
  double delivery_time_s = 0.0;  ///< sample_time_s + latency [s]: when it becomes available.
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();  ///< Noisy centre of mass, world ENU.
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();  ///< Noisy W_R_B.
};

/// Lock-step simulator of a Crazyflie 2.x flown through its onboard attitude controller, as the
/// rectifier sees it over the radio: std + Eigen only, time is always an argument, no clock, no
/// I/O, no heap allocation and no exceptions in setCommand/stepTo/popMocap.
///
/// Dynamics (full nonlinear rigid body, integrated with fixed-step RK4, quaternion renormalised
/// after every step):
///   ṙ = v                                                          eq. (2)
///   m·v̇ = −m·g·e₃ + R·e₃·ΣF_i + F_wind − R·diag(d)·Rᵀ·v            eq. (3) + wind + drag
///   Ṙ = R·[Ω]×   (as q̇ = ½·q⊗(0, Ω))                               eq. (4)
///   J·Ω̇ = M − Ω × J·Ω                                              eq. (5)
///   τ·Ḟ_i = F_i*(PWM_i) − F_i,  F_i* = c2·PWM_i² + c1·PWM_i + c0 (0 if PWM_i = 0)   eq. (13)
/// Rotors 1..4 at (x, y) = d·(+1,−1), d·(−1,−1), d·(−1,+1), d·(+1,+1) with d = arm/√2
/// (front-right, back-right, back-left, front-left, the Crazyflie numbering). Torque
///   M = Σ r_i × (0, 0, F_i) + (0, 0, κ·Σ s_i·F_i),  s = (−1, +1, −1, +1):
/// rotors 1 and 3 turn counter-clockwise seen from above (reaction torque −z), 2 and 4 clockwise.
///
/// Onboard controller (every 1/controller_rate_hz, zero-order hold between): measured roll,
/// pitch from the exact state (Z-X-Y angles of eq. (1)), angle PI → rate PID → roll/pitch
/// outputs; yaw-rate PI → yaw output (AttitudeControllerGains). Mixed like the firmware's power
/// distribution, in PWM space, with u_x, u_y, u_z positive about body +x, +y, +z:
///   PWM_1 = T − u_x/2 − u_y/2 − u_z      PWM_2 = T − u_x/2 + u_y/2 + u_z
///   PWM_3 = T + u_x/2 + u_y/2 − u_z      PWM_4 = T + u_x/2 − u_y/2 + u_z
/// each clamped to [0, 65535]. With setpoint thrust T = 0 the outputs and integrators are zero
/// and all motors stop (firmware behaviour).
///
/// Floor: while the centre is on the floor and the net vertical force does not lift it, the
/// vehicle rests: z = floor, v = 0, Ω = 0, level with its yaw kept (legs on a flat floor; no
/// sliding, no bouncing). It lifts off as soon as thrust + wind exceed its weight. A touchdown
/// (centre crossing the floor in flight) ends in a crash if the descent speed exceeds
/// floor_crash_speed_mps or the tilt exceeds floor_crash_tilt_rad, else the vehicle rests.
/// After any crash the vehicle is frozen where it crashed (motors off, v = Ω = 0) until reset;
/// time, mocap and wind keep running.
class QuadrotorSim {
 public:
  /// Capacity of the mocap delivery ring buffer; validate() requires latency·rate + 2 ≤ it.
  static constexpr int kMocapBufferSize = 64;
  /// Most entries of QuadrotorSimParams::mocap_outages.
  static constexpr int kMaxMocapOutages = 64;

  /// Precondition: params.validate() is empty. With invalid parameters the simulator is inert:
  /// valid() is false and stepTo/setCommand/popMocap do nothing. Starts as reset(0, 0, 0).
  explicit QuadrotorSim(const QuadrotorSimParams& params);

  /// True when the parameters passed validate().
  bool valid() const { return valid_; }

  /// At rest at position_m (world [m]; z below the floor is raised to it) with yaw ψ [rad],
  /// level, motors off, thrust locked, no crash, controller and wind reset, mocap buffer
  /// emptied, random processes re-seeded from params.seed. Time becomes t_s [s]; a mocap sample
  /// is taken at t_s.
  void reset(const Eigen::Vector3d& position_m, double yaw_rad, double t_s = 0.0);

  /// Like reset() but starting from an arbitrary exact state (pose, velocity, body rates, motor
  /// thrusts; state.time_s becomes the time; every flag is ignored). For tests. The orientation
  /// is normalised, the vehicle is thrust locked, and it rests on the floor (v = Ω = 0, level)
  /// if its centre is on or below it.
  void resetToState(const QuadrotorState& state);

  /// A command arriving over the radio at t_s [s]: first stepTo(t_s), then the firmware rules,
  /// documented once here:
  ///  - deadband: thrust_pwm < thrust_deadband_pwm (or non-finite) counts as 0; thrust is
  ///    clamped to 65535; non-finite angles or rates count as 0;
  ///  - thrust lock: after reset every command is ignored (motors off) until one with thrust 0
  ///    (after the deadband) arrives; that one and all later ones are accepted;
  ///  - watchdog: if no command has arrived for more than command_level_timeout_s, the setpoint
  ///    levels out (roll = pitch = yaw rate = 0, thrust kept); after more than
  ///    command_stop_timeout_s its thrust becomes 0, so the motors stop. The next command
  ///    resumes normal flight (the thrust lock does not re-engage, as in the firmware).
  ///    Commands ignored by the thrust lock do not feed the watchdog.
  /// A stamp before time() counts as time().
  void setCommand(const CrazyflieCommand& command, double t_s);

  /// Advances in whole physics steps to the last step time ≤ t_s (within 1e-6 step). Does
  /// nothing for t_s ≤ time(). Deterministic; allocation-free.
  void stepTo(double t_s);

  /// Simulation time [s]: reset time + steps · physics_step_s.
  double time() const { return state_.time_s; }

  /// Exact state at time().
  const QuadrotorState& state() const { return state_; }

  /// The crash, if any, since the last reset.
  const CrashReport& crash() const { return crash_; }

  /// Pops the oldest buffered mocap sample whose delivery_time_s ≤ t_now_s (within 1 ns) into
  /// *out and returns true; false (and *out untouched) if none is due. Call in a loop to drain.
  /// Samples are taken at reset time + k/mocap_rate_hz of the exact state with fresh noise;
  /// when the buffer is full the oldest undelivered sample is dropped (droppedMocapSamples()).
  bool popMocap(double t_now_s, MocapSample* out);

  /// Number of mocap samples overwritten before they were popped, since reset.
  std::uint64_t droppedMocapSamples() const { return mocap_dropped_; }

  const QuadrotorSimParams& params() const { return params_; }

 private:
  struct PidState {
    double integral = 0.0;
    double previous_error = 0.0;
    bool has_previous = false;
  };

  void resetCommon(double t_s);
  void step();
  void updateSetpoint();
  void runController();
  void updateWind();
  void integrateFlight();
  void checkCollisions();
  void restOnFloor();
  void recordCrash(CrashReason reason, int obstacle_index);
  void sampleMocap();
  double gaussian(std::mt19937_64* engine, bool* has_spare, double* spare);
  bool liftsOff() const;

  QuadrotorSimParams params_;
  bool valid_ = false;
  double step_s_ = 0.0;
  int controller_every_steps_ = 1;
  int mocap_every_steps_ = 1;
  std::array<Eigen::Vector2d, 4> rotor_xy_m_{};
  Eigen::Vector4d rotor_yaw_sign_ = Eigen::Vector4d::Zero();

  QuadrotorState state_;
  CrashReport crash_;
  double reset_time_s_ = 0.0;
  std::int64_t step_count_ = 0;

  // Commands.
  CrazyflieCommand last_command_;  ///< After deadband; valid once unlocked.
  double last_command_time_s_ = 0.0;
  bool has_command_ = false;

  // Controller.
  PidState roll_angle_, pitch_angle_, roll_rate_, pitch_rate_, yaw_rate_;
  Eigen::Vector4d motor_target_thrust_n_ = Eigen::Vector4d::Zero();

  // Random processes: separate streams so that turning wind on does not change mocap noise.
  std::mt19937_64 wind_rng_;
  std::mt19937_64 mocap_rng_;
  std::mt19937_64 dropout_rng_;
  bool wind_has_spare_ = false, mocap_has_spare_ = false;
  double wind_spare_ = 0.0, mocap_spare_ = 0.0;

  // Mocap ring buffer: mocap_head_ is the oldest sample, mocap_count_ how many are buffered.
  std::array<MocapSample, kMocapBufferSize> mocap_buffer_{};
  int mocap_head_ = 0;
  int mocap_count_ = 0;
  std::uint64_t mocap_dropped_ = 0;
};

}  // namespace cbf_teleop
