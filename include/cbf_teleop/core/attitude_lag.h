// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
#pragma once

#include <Eigen/Core>

#include <array>

namespace cbf_teleop {

/// How the vehicle responds to a command sent over the radio (the onboard attitude loop and the
/// motors as identify_vehicle measures them), as LagPredictor models it. Every time ≥ 0 [s].
struct LagTiming {
  double radio_latency_s = 0.0;  ///< cmd_vel → firmware.
  /// The attitude loop as a dead time θ and a first-order lag τ of the horizontal acceleration
  /// (in the yaw-aligned frame, where roll and pitch act): τ·ḃ = b_cmd(t − r − θ) − b.
  double attitude_dead_time_s = 0.0;
  double attitude_time_constant_s = 0.0;  ///< τ, > 0.
  double motor_time_constant_s = 0.0;     ///< τ_m of the vertical acceleration and the thrust.
  double yaw_rate_time_constant_s = 0.0;  ///< τ_ψ of the yaw rate (after the dead time).
};

/// What LagPredictor starts a prediction from: the estimate now and the attitude it measured.
struct LagStart {
  double t_s = 0.0;                                        ///< Now [s].
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();    ///< At t_s [m, world].
  Eigen::Vector3d velocity_mps = Eigen::Vector3d::Zero();  ///< At t_s [m/s, world].
  /// The horizontal acceleration of the measured attitude and thrust, in the yaw-aligned frame
  /// of the measured yaw (x' forward, y' left) [m/s²], measured attitude_age_s before t_s.
  Eigen::Vector2d horizontal_mps2 = Eigen::Vector2d::Zero();
  double yaw_rad = 0.0;         ///< The measured yaw ψ [rad], of the same time.
  double attitude_age_s = 0.0;  ///< ≥ 0 [s].
  double vertical_mps2 = 0.0;  ///< The vertical acceleration now [m/s²] (thrust·cos tilt/m − g).
  /// Added to the modelled acceleration over the whole horizon [m/s², world].
  Eigen::Vector3d bias_mps2 = Eigen::Vector3d::Zero();
  /// The yaw rate [rad/s] of the command being decided now: what the vehicle turns at once the
  /// commands in flight have arrived.
  double yaw_rate_radps = 0.0;
};

/// Where LagPredictor says the vehicle will be.
struct LagPrediction {
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d velocity_mps = Eigen::Vector3d::Zero();
  /// The acceleration then (the lags' states plus the bias) [m/s², world].
  Eigen::Vector3d acceleration_mps2 = Eigen::Vector3d::Zero();
  /// The heading [rad] at the end of the horizontal horizon plus heading_lead_s.
  double yaw_rad = 0.0;
};

/// Predicts the vehicle's state over a horizon from its measured attitude through the identified
/// attitude loop (LagTiming), with the commands still in flight: each command sent is recorded
/// (push()) as the yaw-frame horizontal acceleration it asks for, its vertical acceleration, its
/// collective thrust and its yaw rate; the attitude loop moves the measured acceleration towards
/// them after the radio latency and the dead time; the yaw turns at the commanded rate through
/// its own lag; after the last command sent, the vehicle is taken to keep it. Fixed ring, no
/// allocation.
class LagPredictor {
 public:
  /// Commands kept: at 1 kHz this covers 0.51 s, more than any horizon.
  static constexpr int kCapacity = 512;

  /// Forgets every command: before the first the vehicle produces nothing (it rests or hovers).
  void reset();

  /// Records the command sent at t_s [s] (t_s must not decrease; one at the time of the newest
  /// replaces it): yaw-frame horizontal acceleration [m/s²], vertical acceleration [m/s²], the
  /// collective thrust its PWM gives [N] and its yaw rate [rad/s].
  void push(double t_s, const Eigen::Vector2d& horizontal_yaw_frame_mps2, double vertical_mps2,
            double thrust_n, double yaw_rate_radps);

  /// The collective thrust [N] acting at t_s: the thrusts sent, delayed by the radio latency and
  /// passed through the motor lag from zero at the first command. Cheap when t_s moves forward
  /// by one step; t_s before the previous call is answered from the previous state.
  double thrustAt(double t_s, const LagTiming& timing);

  /// Position, velocity and acceleration at start.t_s + horizon_xy_s (horizontal) and
  /// + horizon_z_s (vertical), each horizon ≥ 0, and the heading heading_lead_s (≥ 0) after the
  /// horizontal one (the yaw rate decided now held beyond the commands in flight).
  LagPrediction predict(const LagStart& start, const LagTiming& timing, double horizon_xy_s,
                        double horizon_z_s, double heading_lead_s) const;

  int size() const { return count_; }

 private:
  struct Entry {
    double t_s = 0.0;
    Eigen::Vector2d horizontal_mps2 = Eigen::Vector2d::Zero();
    double vertical_mps2 = 0.0;
    double thrust_n = 0.0;
    double yaw_rate_radps = 0.0;
  };
  /// The i-th oldest entry. Precondition: i < count_.
  const Entry& oldest(int i) const {
    return ring_[(head_ - count_ + i + 2 * kCapacity) % kCapacity];
  }
  /// The entry acting at s (sent last at or before s), or a zero entry before the first.
  Entry actingAt(double s) const;

  std::array<Entry, kCapacity> ring_{};
  int head_ = 0;  ///< Where the next entry goes.
  int count_ = 0;
  bool wrapped_ = false;  ///< An entry was dropped since reset(): hold the oldest, not zero.
  // thrustAt()'s running state.
  double thrust_t_s_ = 0.0;
  double thrust_n_ = 0.0;
  bool thrust_started_ = false;
};

}  // namespace cbf_teleop
