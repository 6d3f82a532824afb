// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
#pragma once

#include <Eigen/Core>

#include <cmath>

namespace cbf_teleop {

/// The rectifier's view of the vehicle (from the state estimator), world frame ENU. Position and
/// velocity are predicted to the step's time; the attitude is the latest pose's, attitude_age_s
/// old.
struct VehicleState {
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d velocity_mps = Eigen::Vector3d::Zero();
  double yaw_rad = 0.0;    ///< ψ of eq. (1), used in eq. (6)/(7).
  double tilt_rad = 0.0;   ///< Measured tilt, for AccelerationMap::thrust_from_measured_tilt.
  double roll_rad = 0.0;   ///< Measured roll φ of eq. (1) [rad].
  double pitch_rad = 0.0;  ///< Measured pitch θ of eq. (1) [rad].
  /// How long before the state's time the attitude was measured [s, ≥ 0]: the pose's age plus
  /// the latency compensation the position was predicted over.
  double attitude_age_s = 0.0;
  /// The state is a coast on the vehicle model through a gap in the poses, not a measurement:
  /// the models do not learn from it, and its attitude is not a measurement.
  bool coasting = false;
  /// How uncertain the position is [m, ≥ 0]: every position barrier is judged as h − this, so
  /// the vehicle keeps that much further inside (0 with fresh poses).
  double barrier_margin_m = 0.0;
};

/// The estimate's kinematics and attitude are finite (position, velocity, yaw, tilt, roll, pitch
/// and the attitude's age): what the rectifier takes as valid input, and what the supervisor
/// calls a pose it still has.
inline bool finite(const VehicleState& s) {
  return s.position_m.allFinite() && s.velocity_mps.allFinite() && std::isfinite(s.yaw_rad) &&
         std::isfinite(s.tilt_rad) && std::isfinite(s.roll_rad) && std::isfinite(s.pitch_rad) &&
         std::isfinite(s.attitude_age_s);
}

}  // namespace cbf_teleop
