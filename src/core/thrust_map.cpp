// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
#include "cbf_teleop/core/thrust_map.h"

#include <algorithm>
#include <cmath>

#include "cbf_teleop/core/param_range.h"

namespace cbf_teleop {
namespace {

// crazyflie_server clamps cmd_vel's linear.z to 60000 (crazyflie_ros, cmdVelChanged()).
constexpr double kPwmUpperLimit = 60000.0;

double rotorThrust(const ThrustMapParams& p, double pwm) {
  // Horner form of eq. (13).
  return (p.c2_n_per_pwm2 * pwm + p.c1_n_per_pwm) * pwm + p.c0_n;
}

double rotorSlope(const ThrustMapParams& p, double pwm) {
  return 2.0 * p.c2_n_per_pwm2 * pwm + p.c1_n_per_pwm;
}

}  // namespace

std::vector<std::string> ThrustMapParams::validate() const {
  std::vector<std::string> errors;
  const ParamRange finite;
  const bool c2_ok = checkRange("c2_n_per_pwm2", c2_n_per_pwm2, finite, &errors);
  const bool c1_ok = checkRange("c1_n_per_pwm", c1_n_per_pwm, finite, &errors);
  const bool c0_ok = checkRange("c0_n", c0_n, finite, &errors);
  checkRange("num_rotors", num_rotors, atLeast(1.0), &errors);
  checkRange("pwm_min", pwm_min, atLeast(0.0), &errors);
  checkRange("pwm_max", pwm_max, atMost(kPwmUpperLimit), &errors, "crazyflie_server's clamp");
  // Judged whenever both ends are numbers, so one run lists a reversed range with the bounds.
  const bool ends_finite = std::isfinite(pwm_min) && std::isfinite(pwm_max);
  const bool range_ok = ends_finite && pwm_max > pwm_min;
  if (ends_finite && !range_ok) {
    errors.emplace_back("pwm_max: must be greater than pwm_min");
  }

  if (c2_ok && c1_ok && c0_ok && range_ok) {
    // The slope is affine in PWM, so positive at both ends means positive on the whole range.
    if (!(rotorSlope(*this, pwm_min) > 0.0) || !(rotorSlope(*this, pwm_max) > 0.0)) {
      errors.emplace_back(
          "c1_n_per_pwm: with c2_n_per_pwm2, must make the thrust map strictly increasing on "
          "[pwm_min, pwm_max] (2*c2*PWM + c1 > 0 at pwm_min and at pwm_max)");
    }
    if (!(rotorThrust(*this, pwm_min) >= 0.0)) {
      errors.emplace_back(
          "c0_n: with c1_n_per_pwm and c2_n_per_pwm2, must make the thrust at pwm_min "
          "non-negative");
    }
  }
  return errors;
}

double pwmToThrust(const ThrustMapParams& params, double pwm) {
  const double clamped =
      std::isnan(pwm) ? params.pwm_min : std::clamp(pwm, params.pwm_min, params.pwm_max);
  return params.num_rotors * rotorThrust(params, clamped);
}

double thrustToPwm(const ThrustMapParams& params, double thrust_n) {
  if (std::isnan(thrust_n)) return params.pwm_min;
  const double rotor_n = thrust_n / params.num_rotors;
  // Compare with the map's own end values so the ends round-trip exactly and the root below is
  // only taken strictly inside the range.
  if (rotor_n <= rotorThrust(params, params.pwm_min)) return params.pwm_min;
  if (rotor_n >= rotorThrust(params, params.pwm_max)) return params.pwm_max;

  const double c2 = params.c2_n_per_pwm2;
  const double c1 = params.c1_n_per_pwm;
  const double delta = rotor_n - params.c0_n;
  // Root of c2·PWM² + c1·PWM − Δ = 0 on the increasing branch. Inside the range the
  // discriminant is ≥ 0 mathematically; max() only absorbs rounding.
  const double root_d = std::sqrt(std::max(0.0, c1 * c1 + 4.0 * c2 * delta));
  double pwm;
  if (c1 >= 0.0) {
    // 2Δ/(c1 + √D): no cancellation, and it tends to Δ/c1 as c2 → 0, where the textbook
    // (−c1 + √D)/(2c2) loses every digit.
    pwm = 2.0 * delta / (c1 + root_d);
  } else {
    // c1 < 0 with a map increasing on the range implies c2 > 0; √D − c1 = √D + |c1| adds two
    // non-negative numbers, so here the textbook form is the one without cancellation.
    pwm = (root_d - c1) / (2.0 * c2);
  }
  return std::clamp(pwm, params.pwm_min, params.pwm_max);
}

ThrustMapParams crazyflie2ThrustMap() {
  ThrustMapParams p;
  p.c2_n_per_pwm2 = 2.130295e-11;
  p.c1_n_per_pwm = 1.032633e-6;
  p.c0_n = 5.484560e-4;
  p.num_rotors = 4;
  p.pwm_min = 0.0;
  p.pwm_max = 60000.0;
  return p;
}

}  // namespace cbf_teleop
