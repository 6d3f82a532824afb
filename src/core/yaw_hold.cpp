// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
#include "cbf_teleop/core/yaw_hold.h"

#include <algorithm>
#include <cmath>

#include "cbf_teleop/core/angles.h"

namespace cbf_teleop {
namespace {

bool finitePositive(double v) { return std::isfinite(v) && v > 0.0; }
bool finiteNonNegative(double v) { return std::isfinite(v) && v >= 0.0; }

}  // namespace

double wrapToPi(double angle_rad) {
  if (!std::isfinite(angle_rad)) return angle_rad;
  // remainder() is exact and gives [−π, π]; move −π to +π for the half-open interval.
  double r = std::remainder(angle_rad, 2.0 * kPi);
  if (r <= -kPi) r += 2.0 * kPi;
  return r;
}

std::vector<std::string> YawHoldParams::validate() const {
  std::vector<std::string> errors;
  if (!finitePositive(kp_per_s)) errors.emplace_back("kp_per_s: must be finite and > 0");
  if (!finiteNonNegative(ki_per_s2)) errors.emplace_back("ki_per_s2: must be finite and >= 0");
  if (!finiteNonNegative(kd)) errors.emplace_back("kd: must be finite and >= 0");
  const bool max_ok = finitePositive(max_yaw_rate_radps);
  if (!max_ok) errors.emplace_back("max_yaw_rate_dps: must be finite and > 0");
  if (!finiteNonNegative(max_integral_radps)) {
    errors.emplace_back("max_integral_dps: must be finite and >= 0");
  } else if (max_ok && max_integral_radps > max_yaw_rate_radps) {
    errors.emplace_back("max_integral_dps: must be <= max_yaw_rate_dps");
  }
  if (!finitePositive(stick_threshold_radps)) {
    errors.emplace_back("stick_threshold_dps: must be finite and > 0");
  }
  if (!finitePositive(max_dt_s)) errors.emplace_back("max_dt_s: must be finite and > 0");
  if (!std::isfinite(setpoint_rad)) errors.emplace_back("setpoint_deg: must be finite");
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
