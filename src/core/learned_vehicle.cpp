// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
#include "cbf_teleop/core/learned_vehicle.h"

#include <algorithm>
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

VehicleLearning::VehicleLearning(double time_constant_s, double airborne_height_m)
    : time_constant_s_(time_constant_s), airborne_height_m_(airborne_height_m) {}

void VehicleLearning::reset() {
  learned_mps2_.setZero();
  mean_mps2_.setZero();
  spread_m2ps4_.setZero();
  airborne_ = false;
}

void VehicleLearning::add(double t_s, double height_m, const Eigen::Vector3d& disturbance_mps2) {
  if (!disturbance_mps2.allFinite()) return;
  if (!airborne_ && height_m > airborne_height_m_) {
    airborne_ = true;
    airborne_since_s_ = t_s;
  }
  const double dt_s = t_s - last_s_;
  const bool averaging = airborne_ && time_constant_s_ > 0.0 &&
                         t_s - airborne_since_s_ >= time_constant_s_ && dt_s > 0.0;
  last_s_ = t_s;
  if (!averaging) {
    mean_mps2_ = disturbance_mps2;
    spread_m2ps4_.setZero();
    learned_mps2_ = disturbance_mps2;
    return;
  }
  const double gain = std::min(1.0, dt_s / time_constant_s_);
  const Eigen::Vector3d deviation = disturbance_mps2 - mean_mps2_;
  mean_mps2_ += gain * deviation;
  spread_m2ps4_ = (1.0 - gain) * (spread_m2ps4_ + gain * deviation.cwiseProduct(deviation));
  for (int axis = 0; axis < 3; ++axis) {
    const double m2 = mean_mps2_[axis] * mean_mps2_[axis];
    const double total = m2 + spread_m2ps4_[axis];
    learned_mps2_[axis] = total > 0.0 ? mean_mps2_[axis] * m2 / total : 0.0;
  }
}

}  // namespace cbf_teleop
