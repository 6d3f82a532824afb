// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
#pragma once

#include <Eigen/Core>

#include <string>
#include <vector>

namespace cbf_teleop {

/// Tuning of DisturbanceObserver.
struct DisturbanceObserverParams {
  /// Low-pass time constant T [s] of the bias, in [0.05, 10], or 0: no observer (the bias stays
  /// zero).
  double time_constant_s = 0.0;
  double max_mps2 = 0.0;  ///< |d̂| per axis is clamped to this [m/s²], in [0, 5].

  /// Every violated rule as "<prefix>disturbance_time_constant_s: rule" and
  /// "<prefix>max_disturbance_mps2: rule" (empty when valid), keys as in rectifier.yaml.
  std::vector<std::string> validate(const std::string& prefix) const;
};

/// The constant part of the acceleration a model leaves out: a vehicle heavier or lighter than
/// configured, a thrust map that is off, a trim, steady wind. Each update() compares the
/// acceleration the estimate shows over the last step, Δv/Δt of successive estimates, with the
/// one the model says acted, and low-passes the difference into a bias d̂ [m/s², world]:
///   d̂ ← d̂ + min(1, Δt/T)·(Δv/Δt − a_model − d̂),  each axis clamped to ±max_mps2.
/// The first update() after reset() only stores the velocity. No allocation.
class DisturbanceObserver {
 public:
  /// Precondition: params.validate("") is empty.
  explicit DisturbanceObserver(const DisturbanceObserverParams& params) : params_(params) {}

  void reset() {
    bias_mps2_.setZero();
    started_ = false;
  }

  /// Forgets the stored velocity (keeps d̂): the next update() only stores it, so that no Δv
  /// spans a gap in the poses.
  void restart() { started_ = false; }

  /// The estimate's velocity [m/s, world] at t_s [s] and the acceleration [m/s², world] the
  /// model says acts at t_s. A t_s not after the previous one is ignored (bias unchanged).
  void update(double t_s, const Eigen::Vector3d& velocity_mps,
              const Eigen::Vector3d& modelled_mps2);

  /// d̂ [m/s², world]; zero until two updates and when time_constant_s is 0.
  const Eigen::Vector3d& bias() const { return bias_mps2_; }

 private:
  DisturbanceObserverParams params_;
  Eigen::Vector3d bias_mps2_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d velocity_mps_ = Eigen::Vector3d::Zero();
  double t_s_ = 0.0;
  bool started_ = false;
};

/// Tuning of VehicleObserver.
struct VehicleObserverParams {
  DisturbanceObserverParams bias;  ///< Of the horizontal bias d̂ (0: none).
  /// Low-pass time constant T_s [s] of the thrust scale, in [0.05, 10].
  double thrust_scale_time_constant_s = 0.0;
  /// The thrust scale ŝ is kept within 1 ± this, in (0, 1): the envelope of thrust per weight
  /// the vehicle may have relative to its vehicle file.
  double thrust_scale_range = 0.0;

  /// Every violated rule as "<prefix>key: rule" (empty when valid).
  std::vector<std::string> validate(const std::string& prefix) const;
};

/// What the vehicle really does per unit of what its vehicle file says, from the measured
/// attitude: a thrust scale ŝ (true thrust per weight over the configured one: mass, thrust map,
/// battery) and a horizontal bias in two parts, one fixed in the world (wind) and one turning
/// with the vehicle's heading (a trim: the thrust axis leaning in the body frame), so that the
/// vehicle's acceleration is
///   a = ŝ·f + d̂(ψ),   d̂(ψ) = w + R_z(ψ)·b   (horizontal; d̂_z = 0),
/// f the specific thrust of the configured map and mass at the measured attitude and the thrust
/// acting now (LagPredictor::thrustAt()). Each update() takes the acceleration the estimate shows
/// over the last step, Δv/Δt, and with γ = min(1, Δt/T), e = Δv_xy/Δt − ŝ·f_xy − d̂(ψ):
///   ŝ ← ŝ + min(1, Δt/T_s)·((Δv_z/Δt + g)/f_z − ŝ)      while f_z ≥ g/2 (flying),
///   w ← w + γ/2·e,   b ← b + γ/2·R_z(ψ)ᵀ·e,
/// ŝ clamped to 1 ± thrust_scale_range, each part of the bias per axis to ±max_mps2. With the
/// heading still the two parts share the error (their sum follows it with time constant T); a
/// turning heading tells them apart, so a trim stays right while the vehicle yaws. Because f
/// comes from the measured attitude, not from the commands, a stick slammed against the attitude
/// loop does not enter ŝ or d̂. No allocation.
class VehicleObserver {
 public:
  /// Precondition: params.validate("") is empty.
  explicit VehicleObserver(const VehicleObserverParams& params) : params_(params) {}

  /// Forgets everything: ŝ = 1, d̂ = 0.
  void reset();

  /// Forgets the stored velocity (keeps ŝ and d̂): the next update() only stores, so that no
  /// Δv spans a gap in the poses or a time on the ground.
  void restart() { started_ = false; }

  /// The estimate's velocity [m/s, world] and heading ψ [rad] at t_s [s] and the configured
  /// specific thrust f [m/s², world] acting at t_s. A t_s not after the previous one is ignored.
  void update(double t_s, const Eigen::Vector3d& velocity_mps, double yaw_rad,
              const Eigen::Vector3d& specific_thrust_mps2);

  double thrustScale() const { return thrust_scale_; }
  /// d̂(ψ) [m/s², world] at heading yaw_rad, z = 0.
  Eigen::Vector3d bias(double yaw_rad) const;
  /// Time [s] over which ŝ has learned since reset() (updates with f_z ≥ g/2).
  double thrustScaleLearnedS() const { return learned_s_; }

 private:
  VehicleObserverParams params_;
  double thrust_scale_ = 1.0;
  Eigen::Vector2d world_bias_mps2_ = Eigen::Vector2d::Zero();  ///< w.
  Eigen::Vector2d body_bias_mps2_ = Eigen::Vector2d::Zero();   ///< b, in the yaw-aligned frame.
  Eigen::Vector3d velocity_mps_ = Eigen::Vector3d::Zero();
  double t_s_ = 0.0;
  bool started_ = false;
  double learned_s_ = 0.0;
};

}  // namespace cbf_teleop
