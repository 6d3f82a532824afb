// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <array>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "cbf_teleop/core/angles.h"
#include "cbf_teleop/core/rectifier.h"

namespace cbf_teleop {

/// Largest mocap position noise σ validate() accepts [m]: beyond it the barriers (tens of cm)
/// drown in noise and the estimator never settles.
constexpr double kMaxPositionNoise_m = 0.1;
/// Largest process noise σ validate() accepts [m/s²] (10 g, beyond any quadrotor's thrust).
constexpr double kMaxAccelerationNoise_mps2 = 100.0;
/// Largest jump-gate speed validate() accepts [m/s]: faster than any indoor quadrotor flies.
constexpr double kMaxSpeedGate_mps = 20.0;
/// Largest orientation-gate rate validate() accepts [rad/s] (5000 °/s, beyond a Crazyflie's
/// 2000 °/s gyro range).
constexpr double kMaxRotationRateGate_radps = 5000.0 * kPi / 180.0;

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
  /// Orientation gate: a pose turned further from the last accepted one than
  /// max_rotation_rate_radps·Δt + rotation_jump_margin_rad is rejected (kOrientationJump), Δt
  /// the stamps' difference, as the position gate does. [rad/s], in (0,
  /// kMaxRotationRateGate_radps].
  double max_rotation_rate_radps = 0.0;
  double rotation_jump_margin_rad = 0.0;  ///< Slack of the orientation gate [rad], in [0, π].
  /// A longer gap between poses restarts the filter (velocity unknown again) [s], in (0, 1].
  /// Shorter gaps are bridged on the vehicle model (coast_after_s) and the filter carries on.
  double max_gap_s = 0.0;
  /// Beyond this age of the newest pose [s] the prediction is a coast on the vehicle model: its
  /// acceleration and tilt are the model's (addModelInput()) instead of those of the latest
  /// attitude, the state is marked `coasting`, and its barrier_margin_m grows (below); in
  /// (0, max_gap_s]. Poses that keep coming within it leave the estimate exactly as without
  /// a model.
  double coast_after_s = 0.0;
  /// How wrong the model's acceleration may be while coasting [m/s²], in [0, 20]: the coasting
  /// state's barrier_margin_m is ½·this·(age − coast_after_s)², the position error that much
  /// unmodelled acceleration builds up over the coast.
  double coast_acceleration_error_mps2 = 0.0;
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

/// What the vehicle model expects the vehicle to do from a time on (StateEstimator::
/// addModelInput()): what the commands sent so far make it do once they have arrived.
struct VehicleModelInput {
  Eigen::Vector3d acceleration_mps2 = Eigen::Vector3d::Zero();  ///< World frame, gravity included.
  double tilt_rad = 0.0;                                        ///< Tilt of the thrust axis [rad].
  double yaw_rate_radps = 0.0;                                  ///< ψ̇ [rad/s].
};

/// Why a pose was or was not used.
enum class PoseCheck : std::uint8_t {
  kAccepted = 0,
  kNonFinite,      ///< NaN or Inf in the stamp, position or orientation.
  kBadQuaternion,  ///< Norm far from 1 (|‖q‖ − 1| > 0.1) or zero.
  kNotNewer,       ///< Stamp not later than the last accepted one (duplicate, out of order).
  kJump,           ///< Moved more than max_speed·Δt + jump_margin since the last accepted pose.
  kAheadOfClock,   ///< Stamp more than max_stamp_lead_s after the clock it was fused on.
  /// Turned more than max_rotation_rate·Δt + rotation_jump_margin since the last accepted pose
  /// (a yaw flipped by 180°, a body reported upside down for a frame).
  kOrientationJump,
};
const char* toString(PoseCheck check);

/// Position, velocity, yaw and tilt from time-stamped mocap poses: a Kalman filter per axis
/// (constant velocity plus, optionally, the horizontal acceleration the measured tilt implies as
/// a known input; white-noise acceleration, one level for x and y and one for z), orientation
/// taken from the latest pose (mocap orientation is already precise). Stamps are the pose's own
/// (mocap) times [s]; nothing reads a clock. No allocation after construction.
///
/// Gaps in the poses: up to coast_after_s the latest attitude's acceleration carries the state
/// (as between any two poses); beyond it the vehicle model's (addModelInput()): the estimate
/// coasts on what the commands sent make the vehicle do, the state says `coasting` and carries a
/// barrier margin that grows with the gap's age. The first pose after a gap shorter than
/// max_gap_s is fused against that coast (its covariance grown by the gap), so the velocity is
/// kept; a longer gap restarts the filter. PX4's EKF2 and the Crazyflie's Kalman filter coast
/// on the IMU the same way; here the model of the commands stands in for the accelerometer.
class StateEstimator {
 public:
  /// Model inputs kept (addModelInput()): at a 1 kHz step this covers a gap of 1 s, the longest
  /// max_gap_s allows.
  static constexpr int kModelInputCapacity = 1024;

  /// Precondition: params.validate() is empty.
  explicit StateEstimator(const StateEstimatorParams& params);

  /// Forgets everything (then initialized() is false and ageS() is +∞).
  void reset();

  const StateEstimatorParams& params() const { return params_; }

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

  /// The vehicle model's expectation from t_s [s] on, until the next call. Used only to coast
  /// through gaps (coast_after_s): the coasting state's position and velocity follow its
  /// acceleration, its tilt is the input's, and its yaw the last pose's plus the input's yaw
  /// rate integrated over the whole gap. A t_s earlier than the newest input's, or a non-finite
  /// input, is ignored; an equal t_s replaces the newest. When the ring (kModelInputCapacity) is
  /// full the oldest input is dropped, and the oldest kept one then counts from before it.
  void addModelInput(double t_s, const VehicleModelInput& input);

  /// Model inputs kept (those that may still act after the newest pose).
  int modelInputs() const { return input_count_; }

  /// The barrier margin [m] of a coast whose newest pose is age_s [s] old:
  /// ½·coast_acceleration_error_mps2·(age_s − coast_after_s)² beyond coast_after_s, else 0.
  double coastMarginM(double age_s) const;

  /// The state predicted to t_s with the filter's model (≥ the last stamp: latency compensation
  /// and, beyond coast_after_s, the coast on the model; earlier times return the filtered state
  /// at the last stamp). Precondition: a pose was accepted.
  VehicleState predict(double t_s) const;

 private:
  struct ModelInput {
    double t_s = 0.0;
    VehicleModelInput model;
  };
  /// The i-th oldest kept model input. Precondition: i < input_count_.
  const ModelInput& input(int i) const { return inputs_[(input_head_ + i) % kModelInputCapacity]; }
  /// Index of the newest model input at or before t_s, or −1.
  int inputActingAt(double t_s) const;
  /// Carries (position, velocity) from from_s to to_s > from_s: the latest attitude's
  /// acceleration for the first coast_after_s, then the model's inputs (where there are any).
  void coast(double from_s, double to_s, Eigen::Vector3d* position_m,
             Eigen::Vector3d* velocity_mps) const;
  /// The yaw rate of the model integrated from from_s to to_s [rad] (zero before its first input).
  double coastYawRad(double from_s, double to_s) const;
  /// Drops the model inputs that end before t_s (all but the one acting at t_s and later ones).
  void dropInputsBefore(double t_s);
  /// The orientation gate (max_rotation_rate_radps) for a pose dt_s after the last accepted one.
  bool rotationJump(const Eigen::Quaterniond& orientation, double dt_s) const;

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
  Eigen::Vector3d input_acceleration_mps2_ = Eigen::Vector3d::Zero();     ///< Known input (model).
  Eigen::Quaterniond last_orientation_ = Eigen::Quaterniond::Identity();  ///< Normalised.

  std::array<ModelInput, kModelInputCapacity> inputs_{};
  int input_head_ = 0;   ///< Oldest kept input.
  int input_count_ = 0;  ///< Inputs kept.
};

}  // namespace cbf_teleop
