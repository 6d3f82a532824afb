// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
#pragma once

#include <Eigen/Core>

#include "cbf_teleop/core/attitude_map.h"

namespace cbf_teleop {

/// The vehicle as the rectifier's disturbance observer has learned it, for flying without poses
/// (the coast through a mocap gap, the pose-lost landing). The observer's bias d̂ (RectifierResult
/// ::disturbance_mps2) is read physically: its vertical part as a thrust scale, because what
/// makes a vehicle hover at another thrust than configured — a thrust map that is off, a
/// heavier or lighter vehicle, a battery that sags — scales every thrust it is commanded, so a
/// landing that commands less than hover must scale too; its horizontal part as a bias that does
/// not depend on the command (trim, steady wind). The specific thrust a command of thrust F along
/// the body axis b₃ produces is s·F/m·b₃, so the vehicle accelerates at
///   a = s·F/m·b₃ − g·e₃ + (b_x, b_y, 0).
/// s is learned where the vehicle flew, near hover: there d̂_z = (s − 1)·g/s, so s = g/(g − d̂_z).
struct LearnedVehicle {
  double mass_kg = 0.0;       ///< Configured mass [kg], > 0.
  double thrust_scale = 1.0;  ///< s: true specific thrust / configured, > 0.
  Eigen::Vector2d horizontal_bias_mps2 = Eigen::Vector2d::Zero();  ///< (b_x, b_y) [m/s², world].

  /// From the observer's d̂ [m/s², world]: s = g/(g − d̂_z), b = (d̂_x, d̂_y). A non-finite d̂, or
  /// one with |d̂_z| ≥ g/2 (no observer learns that), gives the configured vehicle (s = 1, b = 0).
  static LearnedVehicle fromDisturbance(double mass_kg, const Eigen::Vector3d& disturbance_mps2);

  /// The world-frame acceleration [m/s²] of `command` (eq. (3) for the thrust direction) at yaw
  /// ψ, gravity included. Never NaN (as AccelerationMap::toAcceleration()).
  Eigen::Vector3d acceleration(const AttitudeThrust& command, double yaw_rad) const;

  /// The command that makes the vehicle accelerate at `acceleration_mps2` [world] at yaw ψ: the
  /// inverse of acceleration() wherever the thrust it needs points up (else level, zero thrust).
  AttitudeThrust command(const Eigen::Vector3d& acceleration_mps2, double yaw_rad) const;
};

/// Learns the bias LearnedVehicle::fromDisturbance() reads from the rectifier's disturbance
/// observer (d̂ of each rectified step since arming): an exponential average over time_constant_s
/// [s] (0: d̂ itself), each axis shrunk towards zero by m²/(m² + s²), m the average and s² the
/// exponential average of its spread. A steady bias (trim, wind, a thrust map that is off) is
/// kept; one that swings with the pilot's manoeuvres as much as it is large is mostly the
/// observer's own error (its delay model under stick slams), and flying it would push the vehicle
/// away. The observer learns nothing true on the ground (a vehicle that does not move however it
/// is commanded) and settles within its own time constant of the lift-off: until the vehicle has
/// flown time_constant_s above airborne_height_m the result is d̂ itself. No allocation.
class VehicleLearning {
 public:
  /// Preconditions: time_constant_s ≥ 0, airborne_height_m finite.
  VehicleLearning(double time_constant_s, double airborne_height_m);

  /// Forgets everything (arming): disturbance() is zero until the next add().
  void reset();

  /// Takes the observer's d̂ [m/s², world] of a step at t_s [s] (non-decreasing) with the state at
  /// height_m [m]. A non-finite d̂ is ignored.
  void add(double t_s, double height_m, const Eigen::Vector3d& disturbance_mps2);

  /// The learned bias [m/s², world].
  const Eigen::Vector3d& disturbance() const { return learned_mps2_; }

 private:
  double time_constant_s_;
  double airborne_height_m_;
  Eigen::Vector3d learned_mps2_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d mean_mps2_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d spread_m2ps4_ = Eigen::Vector3d::Zero();
  bool airborne_ = false;
  double airborne_since_s_ = 0.0;
  double last_s_ = 0.0;
};

}  // namespace cbf_teleop
