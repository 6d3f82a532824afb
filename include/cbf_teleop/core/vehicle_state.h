// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
#pragma once

#include <Eigen/Core>

namespace cbf_teleop {

/// The rectifier's view of the vehicle (from the state estimator), world frame ENU.
struct VehicleState {
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d velocity_mps = Eigen::Vector3d::Zero();
  double yaw_rad = 0.0;   ///< ψ of eq. (1), used in eq. (6)/(7).
  double tilt_rad = 0.0;  ///< Measured tilt, for AccelerationMap::thrust_from_measured_tilt.
};

}  // namespace cbf_teleop
