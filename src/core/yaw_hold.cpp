// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
#include "cbf_teleop/core/yaw_hold.h"

#include <algorithm>
#include <cmath>

#include "cbf_teleop/core/angles.h"
#include "cbf_teleop/core/param_range.h"

namespace cbf_teleop {

double wrapToPi(double angle_rad) {
  if (!std::isfinite(angle_rad)) return angle_rad;
  // remainder() is exact and gives [−π, π]; move −π to +π for the half-open interval.
  double r = std::remainder(angle_rad, 2.0 * kPi);
  if (r <= -kPi) r += 2.0 * kPi;
  return r;
}

std::vector<std::string> YawHoldParams::validate() const {
  std::vector<std::string> errors;
  checkRange("kp_per_s", kp_per_s, above(0.0), &errors);
  checkRange("ki_per_s2", ki_per_s2, atLeast(0.0), &errors);
  checkRange("kd", kd, atLeast(0.0), &errors);
  // The rates are kept in rad/s and set in deg/s: the rules show degrees.
  const bool max_ok = checkRange("max_yaw_rate_dps", max_yaw_rate_radps, above(0.0), &errors);
  const ParamRange integral = max_ok ? closedRange(0.0, max_yaw_rate_radps) : atLeast(0.0);
  checkRange("max_integral_dps", max_integral_radps, integral.shownIn(kRadToDeg, "deg/s"), &errors,
             max_ok ? "at most max_yaw_rate_dps" : "");
  checkRange("stick_threshold_dps", stick_threshold_radps, above(0.0), &errors);
  checkRange("max_dt_s", max_dt_s, above(0.0), &errors);
  checkRange("setpoint_deg", setpoint_rad, ParamRange(), &errors);
  return errors;
}

YawHold::YawHold(const YawHoldParams& params) : params_(params) { reset(); }

void YawHold::reset() { reset(params_.setpoint_rad); }

void YawHold::reset(double setpoint_rad) {
  setpoint_rad_ = std::isfinite(setpoint_rad) ? wrapToPi(setpoint_rad) : 0.0;
  integral_rad_s_ = 0.0;
  has_last_ = false;
  last_t_s_ = 0.0;
  last_yaw_rad_ = 0.0;
  holding_ = false;
}

double YawHold::update(double t_s, double yaw_measured_rad, double stick_yaw_rate_radps) {
  const bool stick_deflected = std::isfinite(stick_yaw_rate_radps) &&
                               std::fabs(stick_yaw_rate_radps) >= params_.stick_threshold_radps;
  if (!std::isfinite(yaw_measured_rad) || !std::isfinite(t_s)) {
    holding_ = !stick_deflected;
    return stick_deflected ? stick_yaw_rate_radps : 0.0;
  }
  const double yaw = wrapToPi(yaw_measured_rad);
  const double dt = t_s - last_t_s_;
  const bool dt_ok = has_last_ && dt > 0.0 && dt <= params_.max_dt_s;
  // Wrapped difference, so crossing ±π is a small step and not a 2π jump.
  const double yaw_rate = dt_ok ? wrapToPi(yaw - last_yaw_rad_) / dt : 0.0;
  has_last_ = true;
  last_t_s_ = t_s;
  last_yaw_rad_ = yaw;

  if (stick_deflected) {
    setpoint_rad_ = yaw;
    integral_rad_s_ = 0.0;
    holding_ = false;
    return stick_yaw_rate_radps;
  }
  holding_ = true;

  const double max_rate = params_.max_yaw_rate_radps;
  const double error = wrapToPi(setpoint_rad_ - yaw);
  const double p_and_d = params_.kp_per_s * error - params_.kd * yaw_rate;
  const double ki = params_.ki_per_s2;
  if (ki > 0.0 && dt_ok) {
    const double candidate = integral_rad_s_ + error * dt;
    const double unsaturated = p_and_d + ki * candidate;
    // Conditional integration: do not integrate further into a saturated output.
    const bool winding_up = std::fabs(unsaturated) > max_rate && unsaturated * error > 0.0;
    if (!winding_up) integral_rad_s_ = candidate;
    const double limit = params_.max_integral_radps / ki;
    integral_rad_s_ = std::clamp(integral_rad_s_, -limit, limit);
  }
  const double output = p_and_d + (ki > 0.0 ? ki * integral_rad_s_ : 0.0);
  return std::clamp(output, -max_rate, max_rate);
}

}  // namespace cbf_teleop
