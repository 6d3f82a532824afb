// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <array>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "cbf_teleop/core/rectifier.h"

namespace cbf_teleop {

/// Largest mocap position noise σ validate() accepts [m]: beyond it the barriers (tens of cm)
/// drown in noise and the estimator never settles.
constexpr double kMaxPositionNoise_m = 0.1;
/// Largest process noise σ validate() accepts [m/s²] (10 g, beyond any quadrotor's thrust).
constexpr double kMaxAccelerationNoise_mps2 = 100.0;
/// Largest jump-gate speed validate() accepts [m/s]: faster than any indoor quadrotor flies.
constexpr double kMaxSpeedGate_mps = 20.0;

/// Tuning of the mocap state estimator. No defaults: validate() rejects the zero struct.
struct StateEstimatorParams {
  double position_noise_m = 0.0;  ///< Mocap position noise σ [m], in (0, kMaxPositionNoise_m].
  /// Process noise: white acceleration σ [m/s²], in (0, kMaxAccelerationNoise_mps2].
  double acceleration_noise_mps2 = 0.0;
  /// The same for z, in (0, kMaxAccelerationNoise_mps2], or 0: as acceleration_noise_mps2. Thrust
  /// changes the vertical acceleration by g within a motor lag, which the filter does not model (no
  /// thrust input), while the horizontal one follows the attitude loop and, with tilt_acceleration,
  /// its input.
  double vertical_acceleration_noise_mps2 = 0.0;
  /// Jump gate: faster apparent motion is rejected [m/s], in (0, kMaxSpeedGate_mps].
  double max_speed_mps = 0.0;
  double jump_margin_m = 0.0;  ///< Slack of the jump gate [m], in [0, 1].
  double max_gap_s = 0.0;      ///< A longer gap between poses restarts the filter [s], in (0, 1].
  /// How far [s] a pose's stamp may lead the clock it is fused on (addPose() with clock_s), in
  /// [0, 0.5] and below max_gap_s; a pose further ahead is rejected (kAheadOfClock). Mocap on
  /// another machine, or simulated time arriving on its own connection (in lock-step it lags the
  /// poses by tens of milliseconds on a loaded machine), can lead; a stamp far ahead is a wrong
  /// clock, and fusing it would make every later pose "not newer".
  double max_stamp_lead_s = 0.0;
  /// Predict with the horizontal acceleration the measured attitude produces in level flight,
  /// a_xy = g·(Re₃)_xy / (Re₃)_z (R from the latest pose; none beyond 45° of tilt), instead of
  /// none. A constant-velocity filter lags a turning vehicle: in a steady turn its velocity
  /// points where the vehicle went, so it reports motion away from the centre of the turn that
  /// is not there (about 0.02 m/s at 0.5 m/s on a 0.6 m radius). The tube's inner wall then
  /// looked farther than it was. The vertical axis stays constant-velocity (thrust is uncertain).
  bool tilt_acceleration = false;

  /// Every violated rule, as "key: rule" (empty when valid).
  std::vector<std::string> validate() const;
};

/// Why a pose was or was not used.
enum class PoseCheck : std::uint8_t {
  kAccepted = 0,
  kNonFinite,      ///< NaN or Inf in the stamp, position or orientation.
  kBadQuaternion,  ///< Norm far from 1 (|‖q‖ − 1| > 0.1) or zero.
  kNotNewer,       ///< Stamp not later than the last accepted one (duplicate, out of order).
  kJump,           ///< Moved more than max_speed·Δt + jump_margin since the last accepted pose.
  kAheadOfClock,   ///< Stamp more than max_stamp_lead_s after the clock it was fused on.
};
const char* toString(PoseCheck check);

/// Position, velocity, yaw and tilt from time-stamped mocap poses: a Kalman filter per axis
/// (constant velocity plus, optionally, the horizontal acceleration the measured tilt implies as
/// a known input; white-noise acceleration, one level for x and y and one for z), orientation
/// taken from the latest pose (mocap orientation is already precise). Stamps are the pose's own
/// (mocap) times [s]; nothing reads a clock. No allocation after construction.
class StateEstimator {
 public:
  /// Precondition: params.validate() is empty.
  explicit StateEstimator(const StateEstimatorParams& params);

  /// Forgets everything (then initialized() is false and ageS() is +∞).
  void reset();

  /// Checks a pose and, if accepted, fuses it. orientation is world ← body. No check against a
  /// clock (the overload below is the one for live data).
  PoseCheck addPose(double stamp_s, const Eigen::Vector3d& position_m,
                    const Eigen::Quaterniond& orientation);

  /// The same, fused at clock_s [s] (the time of the step that will use it, on the stamps' time
  /// base): a stamp later than clock_s + max_stamp_lead_s is rejected (kAheadOfClock) before any
  /// other check, so it never becomes the newest stamp.
  PoseCheck addPose(double stamp_s, const Eigen::Vector3d& position_m,
                    const Eigen::Quaterniond& orientation, double clock_s);

  /// True after two accepted poses since the last (re)start, so that velocity is observed.
  bool initialized() const { return accepted_since_start_ >= 2; }

  /// Age [s] of the newest accepted pose at t_now_s; +∞ when there is none.
  double ageS(double t_now_s) const {
    return has_pose_ ? t_now_s - last_stamp_s_ : std::numeric_limits<double>::infinity();
  }

  /// Stamp [s] of the newest accepted pose; −∞ when there is none.
  double lastStampS() const {
    return has_pose_ ? last_stamp_s_ : -std::numeric_limits<double>::infinity();
  }

  /// Consecutive poses rejected since the last accepted one.
  std::uint64_t consecutiveRejections() const { return consecutive_rejections_; }

  /// The state predicted to t_s with the filter's model (≥ the last stamp: latency compensation;
  /// earlier times return the filtered state at the last stamp). Precondition: a pose was accepted.
  VehicleState predict(double t_s) const;

 private:
  StateEstimatorParams params_;
  bool has_pose_ = false;
  // 64-bit: a mocap that streams for weeks without a gap (2^31 poses are 25 days at 1 kHz)
  // must not overflow them.
  std::uint64_t accepted_since_start_ = 0;
  std::uint64_t consecutive_rejections_ = 0;
  double last_stamp_s_ = 0.0;
  Eigen::Vector3d last_measurement_m_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d position_m_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d velocity_mps_ = Eigen::Vector3d::Zero();
  /// Position/velocity covariance: [0] of x and of y (the same), [1] of z.
  std::array<Eigen::Matrix2d, 2> covariance_{Eigen::Matrix2d::Zero(), Eigen::Matrix2d::Zero()};
  double yaw_rad_ = 0.0;
  double tilt_rad_ = 0.0;
  double roll_rad_ = 0.0;
  double pitch_rad_ = 0.0;
  Eigen::Vector3d input_acceleration_mps2_ = Eigen::Vector3d::Zero();  ///< Known input (model).
};

}  // namespace cbf_teleop
