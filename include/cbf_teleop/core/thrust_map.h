// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
#pragma once

#include <string>
#include <vector>

namespace cbf_teleop {

/// Motor map of eq. (13): the thrust of one rotor as a quadratic in its PWM command,
///   F_i = c2 · PWM² + c1 · PWM + c0   [N],
/// summed over `num_rotors` identical rotors for the collective thrust. crazyflie_ros sends the
/// same PWM to every motor (cmd_vel linear.z), so F = num_rotors · F_i.
struct ThrustMapParams {
  double c2_n_per_pwm2 = 0.0;  ///< [N/PWM²]; the paper's: crazyflie2ThrustMap().
  double c1_n_per_pwm = 0.0;   ///< [N/PWM].
  double c0_n = 0.0;           ///< [N].
  int num_rotors = 4;
  double pwm_min = 0.0;  ///< Lowest PWM sent [PWM units]; crazyflie_ros: 0.
  double pwm_max = 0.0;  ///< Highest PWM sent [PWM units]; crazyflie_ros: 60000.

  /// Every rule this struct breaks, as "key: rule" messages (empty when valid), all of them at
  /// once: coefficients finite, 0 ≤ pwm_min < pwm_max ≤ 60000 (all finite; crazyflie_server clamps
  /// linear.z at 60000, so a larger maximum would be a thrust the rectifier believes in and the
  /// vehicle never gets), num_rotors ≥ 1, and
  /// (checked once the former hold) the map strictly increasing on [pwm_min, pwm_max], i.e.
  /// 2·c2·PWM + c1 > 0 at both ends, with a non-negative thrust at pwm_min.
  std::vector<std::string> validate() const;
};

/// The paper's fit of eq. (13) for one Crazyflie 2.0 (c2 = 2.130295e-11, c1 = 1.032633e-6,
/// c0 = 5.484560e-4, four rotors) over crazyflie_ros' cmd_vel range PWM 0..60000.
ThrustMapParams crazyflie2ThrustMap();

/// Collective thrust [N] for a PWM command, eq. (13) × num_rotors. The PWM is first clamped to
/// [pwm_min, pwm_max]; NaN counts as pwm_min (no thrust).
double pwmToThrust(const ThrustMapParams& params, double pwm);

/// PWM for a collective thrust [N]: the inverse of pwmToThrust(), computed with the numerically
/// stable root 2(F_i − c0)/(c1 + √(c1² + 4·c2·(F_i − c0))) (no cancellation as c2 → 0), with
/// F_i = thrust_n / num_rotors, clamped to [pwm_min, pwm_max]. For c1 < 0 (allowed when c2 > 0
/// keeps the map increasing on the range) it uses the equal (−c1 + √D)/(2·c2), which is the
/// cancellation-free form there. NaN or a thrust at or below the map's minimum gives pwm_min; +∞
/// or a thrust at or above its maximum gives pwm_max. Precondition: params.validate() is empty.
double thrustToPwm(const ThrustMapParams& params, double thrust_n);

}  // namespace cbf_teleop
