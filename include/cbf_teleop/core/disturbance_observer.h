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

}  // namespace cbf_teleop
