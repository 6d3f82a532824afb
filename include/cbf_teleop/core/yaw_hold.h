// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
#pragma once

#include <string>
#include <vector>

namespace cbf_teleop {

/// `angle_rad` wrapped to (−π, π] [rad]. Non-finite input is returned unchanged.
double wrapToPi(double angle_rad);

/// Gains and limits of the yaw hold. Gains and limits have no defaults: validate() rejects the
/// zero-initialised struct. The error e = wrap(setpoint − ψ) is in rad, the output in rad/s.
struct YawHoldParams {
  double kp_per_s = 0.0;   ///< Proportional gain [rad/s per rad], > 0.
  double ki_per_s2 = 0.0;  ///< Integral gain [rad/s per rad·s], ≥ 0 (0 = PD).
  /// Derivative gain on the measured yaw rate [rad/s per rad/s], ≥ 0. The derivative acts on the
  /// measurement (−dψ/dt, from wrapped differences of ψ), so a setpoint change gives no kick.
  double kd = 0.0;
  double max_yaw_rate_radps = 0.0;  ///< Saturation of the PID output [rad/s], > 0.
  /// Anti-windup: |ki·∫e dt| is kept ≤ this [rad/s], in [0, max_yaw_rate_radps].
  double max_integral_radps = 0.0;
  /// |stick yaw rate| below this [rad/s] counts as "stick centred", > 0. Keep it above the
  /// mapping's smallest non-zero output if the mapping has no deadzone of its own.
  double stick_threshold_radps = 0.0;
  /// A step longer than this [s] (a pause in the timer, the first step) neither integrates nor
  /// differentiates, > 0.
  double max_dt_s = 0.0;
  /// Yaw held after reset() [rad]. Default 0, as in the paper (Sec. IV: yaw held at zero).
  double setpoint_rad = 0.0;

  /// Every violated rule, as "key: rule" (empty when valid).
  std::vector<std::string> validate() const;
};

/// The paper's yaw PID (Sec. IV: "the yaw rate controlled by a PID controller to keep the yaw
/// zero"), with the stick kept as an override:
///  * stick centred (|stick| < stick_threshold_radps): output = PID on e = wrap(setpoint − ψ),
///    saturated to ±max_yaw_rate_radps; integral clamped to ±max_integral_radps and frozen while
///    the output saturates in the direction of e (anti-windup);
///  * stick deflected: the stick's rate is returned unchanged, the setpoint follows the measured
///    yaw and the integral is cleared, so releasing the stick holds the heading measured at the
///    last deflected step (the vehicle's own rotation then overshoots a little and is pulled
///    back; nothing jumps at release).
/// A non-finite stick counts as centred; a non-finite yaw or time gives the stick's rate when it
/// is deflected, else 0 rad/s, and leaves the state untouched. dt is the difference of the t_s
/// arguments (no clock is read). No allocation.
class YawHold {
 public:
  /// Precondition: params.validate() is empty.
  explicit YawHold(const YawHoldParams& params);

  /// Setpoint back to params.setpoint_rad, integral and derivative history cleared.
  void reset();
  /// As reset(), holding `setpoint_rad` (wrapped) instead.
  void reset(double setpoint_rad);

  /// Yaw-rate command [rad/s, counter-clockwise positive] at time t_s [s] for the measured yaw
  /// ψ [rad] and the stick's yaw rate [rad/s]. Always finite.
  double update(double t_s, double yaw_measured_rad, double stick_yaw_rate_radps);

  double setpointRad() const { return setpoint_rad_; }
  /// True when the last update() ran the PID (stick centred).
  bool holding() const { return holding_; }
  const YawHoldParams& params() const { return params_; }

 private:
  YawHoldParams params_;
  double setpoint_rad_ = 0.0;
  double integral_rad_s_ = 0.0;  ///< ∫e dt [rad·s].
  bool has_last_ = false;
  double last_t_s_ = 0.0;
  double last_yaw_rad_ = 0.0;
  bool holding_ = false;
};

}  // namespace cbf_teleop
