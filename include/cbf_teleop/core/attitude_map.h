// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
#pragma once

#include <Eigen/Core>

namespace cbf_teleop {

/// Standard gravity [m/s²]. World frame is ENU: gravity is −kGravity_mps2 · e₃.
constexpr double kGravity_mps2 = 9.81;

/// How roll and pitch map to a world-frame horizontal acceleration.
enum class AttitudeModel {
  /// The paper's eq. (6)/(7): small angles, sin x ≈ x, cos x ≈ 1.
  kSmallAngle,
  /// The exact thrust direction of eq. (3): the thrust vector t = a + g·e₃ is parallel to
  /// R(φ, θ, ψ)·e₃ with R of eq. (1).
  kExact,
};

/// An attitude-and-thrust command: what the pilot asks for and what the rectifier sends.
/// Angles are Z-X-Y Euler angles of eq. (1); with crazyflie_ros' cmd_vel signs, positive roll
/// accelerates along −y of the yaw-aligned frame and positive pitch along +x.
struct AttitudeThrust {
  double roll_rad = 0.0;   ///< φ
  double pitch_rad = 0.0;  ///< θ
  double thrust_n = 0.0;   ///< Collective thrust F = Σ F_i [N], ≥ 0.
};

/// Rotation W_R_B of eq. (1) for Z-X-Y Euler angles: R = R_z(ψ)·R_x(φ)·R_y(θ).
Eigen::Matrix3d rotationZxy(double roll_rad, double pitch_rad, double yaw_rad);

/// Roll, pitch, yaw [rad] of a rotation matrix in the Z-X-Y convention of eq. (1).
/// Precondition: R is a rotation. Returns (φ, θ, ψ) with |φ| ≤ π/2 and θ, ψ in (−π, π].
Eigen::Vector3d eulerZxyFromRotation(const Eigen::Matrix3d& rotation);

/// Tilt [rad]: the angle between the body z axis R·e₃ and the world z axis, in [0, π].
double tiltAngle(const Eigen::Matrix3d& rotation);

/// The map between a pilot/rectifier command (roll, pitch, collective thrust) and the
/// world-frame acceleration u the rectifier works with (eq. (6)–(8)), and its inverse.
///
/// Vertical: t_z = a_z + g is
///   F/m                       for kSmallAngle (eq. (6)),
///   F·cos φ·cos θ / m         for kExact,
///   F·cos(tilt_measured) / m  for either model when thrust_from_measured_tilt is set: the
///                             vehicle's real vertical thrust share, which removes the sinking of
///                             eq. (6) at large tilt and the ceiling overshoot of the exact map
///                             while the attitude loop lags (DESIGN.md).
/// Horizontal, in the yaw-aligned frame (x' forward, y' left):
///   kSmallAngle: a_x' = g·θ,            a_y' = −g·φ           (eq. (6))
///   kExact:      a_x' = t_z·tan θ/cos φ, a_y' = −t_z·tan φ     (t ∥ R·e₃)
/// then rotated by the yaw ψ into the world frame.
struct AccelerationMap {
  AttitudeModel model = AttitudeModel::kExact;
  double mass_kg = 0.0;                    ///< > 0.
  bool thrust_from_measured_tilt = false;  ///< See above.
  /// The measured tilt is clamped to this [rad] before its cosine is taken, in (0, π/2), so a
  /// momentary upset does not ask for unbounded thrust.
  double max_compensated_tilt_rad = 0.7;

  /// Command → world-frame acceleration [m/s²] at yaw ψ [rad] and measured tilt [rad] (the latter
  /// used only with thrust_from_measured_tilt). kSmallAngle is eq. (6) as printed, for any ψ;
  /// kExact without thrust_from_measured_tilt is eq. (3), a = R·e₃·F/m − g·e₃.
  /// Never NaN: a non-finite input that is used, a mass that is not positive and finite, or a
  /// non-finite result gives −g·e₃ (the acceleration of zero thrust).
  Eigen::Vector3d toAcceleration(const AttitudeThrust& command, double yaw_rad,
                                 double tilt_measured_rad) const;

  /// World-frame acceleration [m/s²] → command: eq. (7) as printed for kSmallAngle, its exact
  /// counterpart for kExact (then |φ|, |θ| < π/2). The exact inverse of toAcceleration() for the
  /// same yaw and tilt wherever t_z = a_z + g > 0 (for kExact: for commands with |φ|, |θ| < π/2
  /// and F > 0). For t_z ≤ 0 (no up-pointing thrust can give it) the result is level with zero
  /// thrust, and so it is for a non-finite input that is used, a mass that is not positive and
  /// finite, a vertical share κ ≤ 0 (max_compensated_tilt_rad ≥ π/2) or a non-finite result:
  /// the output is always finite, with thrust ≥ 0.
  AttitudeThrust toAttitude(const Eigen::Vector3d& acceleration_mps2, double yaw_rad,
                            double tilt_measured_rad) const;

  /// The factor κ with t_z = κ·F/m for a command of roll φ and pitch θ: 1, cos φ cos θ, or
  /// cos(min(|tilt_measured|, max_compensated_tilt_rad)), as above. A NaN measured tilt counts
  /// as the clamp limit.
  double verticalThrustShare(double roll_rad, double pitch_rad, double tilt_measured_rad) const;
};

}  // namespace cbf_teleop
