// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
#include "cbf_teleop/core/learned_vehicle.h"

#include <cmath>

namespace cbf_teleop {
namespace {

/// The thrust direction of the command's own roll and pitch (eq. (3)), not the measured tilt.
AccelerationMap exactMap(double mass_kg) {
  AccelerationMap map;
  map.model = AttitudeModel::kExact;
  map.mass_kg = mass_kg;
  map.thrust_from_measured_tilt = false;
  return map;
}

}  // namespace

LearnedVehicle LearnedVehicle::fromDisturbance(double mass_kg,
                                               const Eigen::Vector3d& disturbance_mps2) {
  LearnedVehicle vehicle;
  vehicle.mass_kg = mass_kg;
  if (!disturbance_mps2.allFinite() || !(std::fabs(disturbance_mps2.z()) < 0.5 * kGravity_mps2)) {
    return vehicle;
  }
  vehicle.thrust_scale = kGravity_mps2 / (kGravity_mps2 - disturbance_mps2.z());
  vehicle.horizontal_bias_mps2 = disturbance_mps2.head<2>();
  return vehicle;
}

Eigen::Vector3d LearnedVehicle::acceleration(const AttitudeThrust& command, double yaw_rad) const {
  const Eigen::Vector3d g_e3(0.0, 0.0, kGravity_mps2);
  const Eigen::Vector3d specific_thrust =
      exactMap(mass_kg).toAcceleration(command, yaw_rad, 0.0) + g_e3;
  Eigen::Vector3d a = thrust_scale * specific_thrust - g_e3;
  a.head<2>() += horizontal_bias_mps2;
  return a;
}

AttitudeThrust LearnedVehicle::command(const Eigen::Vector3d& acceleration_mps2,
                                       double yaw_rad) const {
  const Eigen::Vector3d g_e3(0.0, 0.0, kGravity_mps2);
  Eigen::Vector3d specific_thrust = acceleration_mps2 + g_e3;
  specific_thrust.head<2>() -= horizontal_bias_mps2;
  return exactMap(mass_kg).toAttitude(specific_thrust / thrust_scale - g_e3, yaw_rad, 0.0);
}

}  // namespace cbf_teleop
