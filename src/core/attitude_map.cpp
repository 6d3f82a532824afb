// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
#include "cbf_teleop/core/attitude_map.h"

#include <algorithm>
#include <cmath>

namespace cbf_teleop {
namespace {

bool allFinite(const Eigen::Vector3d& v) { return v.allFinite(); }

// The acceleration of zero thrust: what every invalid input maps to.
Eigen::Vector3d freeFall() { return Eigen::Vector3d(0.0, 0.0, -kGravity_mps2); }

}  // namespace

Eigen::Matrix3d rotationZxy(double roll_rad, double pitch_rad, double yaw_rad) {
  const double sf = std::sin(roll_rad), cf = std::cos(roll_rad);
  const double st = std::sin(pitch_rad), ct = std::cos(pitch_rad);
  const double sp = std::sin(yaw_rad), cp = std::cos(yaw_rad);
  Eigen::Matrix3d r;
  // Eq. (1), entry by entry.
  r << cp * ct - sf * sp * st, -cf * sp, cp * st + ct * sf * sp,  //
      ct * sp + cp * sf * st, cf * cp, sp * st - cp * ct * sf,    //
      -cf * st, sf, cf * ct;
  return r;
}

Eigen::Vector3d eulerZxyFromRotation(const Eigen::Matrix3d& rotation) {
  // R(2,1) = sin φ; clamp so rounding just outside [-1, 1] does not give NaN.
  const double roll = std::asin(std::clamp(rotation(2, 1), -1.0, 1.0));
  const double pitch = std::atan2(-rotation(2, 0), rotation(2, 2));
  const double yaw = std::atan2(-rotation(0, 1), rotation(1, 1));
  return Eigen::Vector3d(roll, pitch, yaw);
}

double tiltAngle(const Eigen::Matrix3d& rotation) {
  // atan2 of (horizontal, vertical) parts of R·e₃ stays accurate near 0 and π, where acos of
  // R(2,2) loses half its digits.
  return std::atan2(std::hypot(rotation(0, 2), rotation(1, 2)), rotation(2, 2));
}

double AccelerationMap::verticalThrustShare(double roll_rad, double pitch_rad,
                                            double tilt_measured_rad) const {
  if (thrust_from_measured_tilt) {
    // fmin ignores a NaN operand: a NaN tilt counts as the clamp limit.
    return std::cos(std::fmin(std::fabs(tilt_measured_rad), max_compensated_tilt_rad));
  }
  if (model == AttitudeModel::kSmallAngle) return 1.0;
  return std::cos(roll_rad) * std::cos(pitch_rad);
}

Eigen::Vector3d AccelerationMap::toAcceleration(const AttitudeThrust& command, double yaw_rad,
                                                double tilt_measured_rad) const {
  if (!std::isfinite(command.roll_rad) || !std::isfinite(command.pitch_rad) ||
      !std::isfinite(command.thrust_n) || !std::isfinite(yaw_rad) ||
      (thrust_from_measured_tilt && !std::isfinite(tilt_measured_rad)) || !std::isfinite(mass_kg) ||
      !(mass_kg > 0.0)) {
    return freeFall();
  }
  const double phi = command.roll_rad;
  const double theta = command.pitch_rad;
  const double sp = std::sin(yaw_rad), cp = std::cos(yaw_rad);
  Eigen::Vector3d a;
  if (model == AttitudeModel::kSmallAngle) {
    // Eq. (6) as printed.
    const double g = kGravity_mps2;
    const double kappa = verticalThrustShare(phi, theta, tilt_measured_rad);
    a << g * (theta * cp + phi * sp), g * (theta * sp - phi * cp),
        kappa * command.thrust_n / mass_kg - g;
  } else if (!thrust_from_measured_tilt) {
    // Eq. (3): a = R·e₃·F/m − g·e₃, with R·e₃ the last column of eq. (1).
    const double sf = std::sin(phi), cf = std::cos(phi);
    const double st = std::sin(theta), ct = std::cos(theta);
    const double f_per_m = command.thrust_n / mass_kg;
    a << f_per_m * (cp * st + ct * sf * sp), f_per_m * (sp * st - cp * ct * sf),
        f_per_m * (cf * ct) - kGravity_mps2;
  } else {
    // Thrust direction from the commanded angles, vertical magnitude from the measured tilt.
    const double t_z =
        verticalThrustShare(phi, theta, tilt_measured_rad) * command.thrust_n / mass_kg;
    const double ax_yaw = t_z * std::tan(theta) / std::cos(phi);
    const double ay_yaw = -t_z * std::tan(phi);
    a << cp * ax_yaw - sp * ay_yaw, sp * ax_yaw + cp * ay_yaw, t_z - kGravity_mps2;
  }
  return allFinite(a) ? a : freeFall();
}

AttitudeThrust AccelerationMap::toAttitude(const Eigen::Vector3d& acceleration_mps2, double yaw_rad,
                                           double tilt_measured_rad) const {
  const AttitudeThrust level{};
  if (!allFinite(acceleration_mps2) || !std::isfinite(yaw_rad) ||
      (thrust_from_measured_tilt && !std::isfinite(tilt_measured_rad)) || !std::isfinite(mass_kg) ||
      !(mass_kg > 0.0)) {
    return level;
  }
  const double t_z = acceleration_mps2.z() + kGravity_mps2;
  // Written as !(t_z > 0) so that no comparison with a NaN slips through.
  if (!(t_z > 0.0)) return level;

  const double a1 = acceleration_mps2.x(), a2 = acceleration_mps2.y();
  const double sp = std::sin(yaw_rad), cp = std::cos(yaw_rad);
  AttitudeThrust out;
  if (model == AttitudeModel::kSmallAngle) {
    // Eq. (7) as printed.
    out.roll_rad = (a1 * sp - a2 * cp) / kGravity_mps2;
    out.pitch_rad = (a1 * cp + a2 * sp) / kGravity_mps2;
    const double kappa = verticalThrustShare(out.roll_rad, out.pitch_rad, tilt_measured_rad);
    if (!(kappa > 0.0)) return level;
    out.thrust_n = mass_kg * t_z / kappa;
  } else {
    // Yaw-aligned frame: a_x' forward, a_y' left.
    const double ax_yaw = cp * a1 + sp * a2;
    const double ay_yaw = -sp * a1 + cp * a2;
    // t ∥ R·e₃ = [sθ, −sφ·cθ, cφ·cθ] in that frame: φ = atan(−t_y'/t_z) and
    // tan θ = t_x'·cos φ / t_z = t_x' / hypot(t_z, t_y'), both with t_z > 0 so |φ|, |θ| < π/2.
    const double t_yz = std::hypot(t_z, ay_yaw);
    out.roll_rad = std::atan2(-ay_yaw, t_z);
    out.pitch_rad = std::atan2(ax_yaw, t_yz);
    if (thrust_from_measured_tilt) {
      const double kappa = verticalThrustShare(out.roll_rad, out.pitch_rad, tilt_measured_rad);
      if (!(kappa > 0.0)) return level;
      out.thrust_n = mass_kg * t_z / kappa;
    } else {
      // F/m = ‖t‖, equal to t_z / (cφ·cθ) without dividing by a small cosine.
      out.thrust_n = mass_kg * std::hypot(ax_yaw, t_yz);
    }
  }
  if (!std::isfinite(out.roll_rad) || !std::isfinite(out.pitch_rad) ||
      !std::isfinite(out.thrust_n)) {
    return level;
  }
  return out;
}

}  // namespace cbf_teleop
