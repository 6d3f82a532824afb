// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
#include "cbf_teleop/core/landing.h"

#include <algorithm>
#include <cmath>

#include "cbf_teleop/core/attitude_map.h"

namespace cbf_teleop {

double LandingParams::descentSpeedMps(double landing_s) const {
  return std::min(max_speed_mps, start_speed_mps + speed_ramp_mps2 * std::max(0.0, landing_s));
}

CrazyflieCommand landingCommand(const LandingParams& params, const LearnedVehicle& vehicle,
                                const ThrustMapParams& thrust_map, const VehicleState& state,
                                double landing_s) {
  const double k = params.velocity_gain_per_s;
  Eigen::Vector3d a;
  a.head<2>() = -k * state.velocity_mps.head<2>();
  const double vz_error = -params.descentSpeedMps(landing_s) - state.velocity_mps.z();
  a.z() = std::clamp(k * vz_error, -params.max_vertical_accel_mps2, params.max_vertical_accel_mps2);
  // The thrust tilts at most max_tilt_rad: the horizontal part of the specific thrust it needs
  // (a + g·e₃ less the learned bias) is shortened in its own direction, so a fast vehicle brakes
  // at the largest deceleration the tilt gives and then proportionally.
  Eigen::Vector2d horizontal = a.head<2>() - vehicle.horizontal_bias_mps2;
  const double max_horizontal =
      std::max(0.0, a.z() + kGravity_mps2) * std::tan(params.max_tilt_rad);
  const double norm = horizontal.norm();
  if (norm > max_horizontal) {
    horizontal *= max_horizontal / norm;
    a.head<2>() = horizontal + vehicle.horizontal_bias_mps2;
  }
  AttitudeThrust attitude = vehicle.command(a, state.yaw_rad);
  // Roll and pitch are each within the thrust's tilt; the clamp only guards rounding.
  attitude.roll_rad = std::clamp(attitude.roll_rad, -params.max_tilt_rad, params.max_tilt_rad);
  attitude.pitch_rad = std::clamp(attitude.pitch_rad, -params.max_tilt_rad, params.max_tilt_rad);
  CrazyflieCommand command;
  command.roll_rad = attitude.roll_rad;
  command.pitch_rad = attitude.pitch_rad;
  command.yaw_rate_radps = 0.0;
  command.thrust_pwm = thrustToPwm(thrust_map, attitude.thrust_n);
  return command;
}

}  // namespace cbf_teleop
