// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
#pragma once

#include <Eigen/Core>

#include <array>

namespace cbf_teleop {

/// The accelerations the rectifier commanded [m/s², world], each with the time it was sent [s],
/// in a fixed ring (no allocation), and the state they carry the vehicle to once they have all
/// arrived: the predictor of predictor-feedback CBFs for input delay (Molnar, Orosz, Ames,
/// "Safety-critical control with input delay", IEEE TCST 2022). The chain radio latency +
/// attitude loop (horizontal) or radio latency + motors (vertical) is modelled as a pure delay D:
/// the vehicle's acceleration at time s is the command sent at s − D. Then, for a double
/// integrator, the state at t + D predicted with the commands sent in [t − D, t) is exact, and
/// the command sent at t acts on that predicted state without delay.
class CommandHistory {
 public:
  /// Commands kept: at 1 kHz this covers 0.51 s, more than any delay RectifierParams allows.
  static constexpr int kCapacity = 512;

  /// Forgets every command: before the first one the vehicle is taken to produce no acceleration
  /// (it rests, or hovers, when the rectifier is reset on arming).
  void reset() {
    count_ = 0;
    head_ = 0;
    wrapped_ = false;
  }

  /// Records that û [m/s², world] was sent at t_s [s] and holds until the next one. t_s must not
  /// decrease; a command at the time of the newest one replaces it. When the ring is full the
  /// oldest command is dropped and the oldest kept one counts as held since before it.
  void push(double t_s, const Eigen::Vector3d& u_mps2);

  /// Position [m] and velocity [m/s] at t_s + D of a vehicle at (position_m, velocity_mps) at t_s
  /// whose acceleration is the commands delayed by D: D = delay_xy_s for x and y, delay_z_s for
  /// z (each ≥ 0). Commands after t_s are ignored (they have not been sent yet).
  void predict(double t_s, double delay_xy_s, double delay_z_s, const Eigen::Vector3d& position_m,
               const Eigen::Vector3d& velocity_mps, Eigen::Vector3d* predicted_position_m,
               Eigen::Vector3d* predicted_velocity_mps) const;

  /// The command [m/s²] that acts at t_s on a vehicle whose acceleration is the commands delayed
  /// by D (delay_xy_s for x and y, delay_z_s for z): the one sent last at or before t_s − D; zero
  /// before the first (the oldest kept one once the ring has wrapped).
  Eigen::Vector3d actingAt(double t_s, double delay_xy_s, double delay_z_s) const;

  /// Commands kept (at most kCapacity).
  int size() const { return count_; }

 private:
  struct Entry {
    double t_s = 0.0;
    Eigen::Vector3d u_mps2 = Eigen::Vector3d::Zero();
  };
  /// The i-th newest entry (0 = newest). Precondition: i < count_.
  const Entry& newest(int i) const { return ring_[(head_ - 1 - i + 2 * kCapacity) % kCapacity]; }

  std::array<Entry, kCapacity> ring_{};
  int head_ = 0;  ///< Where the next entry goes.
  int count_ = 0;
  bool wrapped_ = false;  ///< An entry was dropped since reset(): hold the oldest, not zero.
};

}  // namespace cbf_teleop
