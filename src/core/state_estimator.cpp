// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
#include "cbf_teleop/core/state_estimator.h"

#include <algorithm>
#include <cmath>

#include "cbf_teleop/core/attitude_map.h"

namespace cbf_teleop {
namespace {

bool positiveFinite(double x) { return std::isfinite(x) && x > 0.0; }

/// Prior velocity σ [m/s] when a filter (re)starts: the vehicle may already be moving.
constexpr double kInitialVelocitySigma_mps = 1.0;

/// cos 45°: beyond this tilt the level-flight model is not used (StateEstimatorParams).
constexpr double kMaxModelTiltCos = 0.70710678118654752;

/// StateEstimatorParams::tilt_acceleration: g·(Re₃)_xy / (Re₃)_z, zero beyond 45° of tilt.
Eigen::Vector3d levelFlightAcceleration(const Eigen::Matrix3d& rotation) {
  const Eigen::Vector3d e3 = rotation.col(2);
  if (!(e3.z() >= kMaxModelTiltCos)) return Eigen::Vector3d::Zero();
  return Eigen::Vector3d(kGravity_mps2 * e3.x() / e3.z(), kGravity_mps2 * e3.y() / e3.z(), 0.0);
}

}  // namespace

const char* toString(PoseCheck check) {
  switch (check) {
    case PoseCheck::kAccepted:
      return "accepted";
    case PoseCheck::kNonFinite:
      return "non-finite value";
    case PoseCheck::kBadQuaternion:
      return "orientation is not a unit quaternion";
    case PoseCheck::kNotNewer:
      return "stamp not newer than the last pose";
    case PoseCheck::kJump:
      return "position jump no vehicle can make";
    case PoseCheck::kAheadOfClock:
      return "stamp ahead of the clock by more than max_stamp_lead_s";
  }
  return "unknown";
}

std::vector<std::string> StateEstimatorParams::validate() const {
  // Upper bounds from physics: beyond them the filter no longer filters (a σ of metres trusts
  // no pose, so the estimator never settles and the vehicle never arms) and the jump gate no
  // longer gates (1e300 m/s fuses a 100 m mocap glitch). Each is generous for any indoor
  // quadrotor with a mocap system.
  std::vector<std::string> errors;
  if (!(positiveFinite(position_noise_m) && position_noise_m <= kMaxPositionNoise_m)) {
    errors.push_back("position_noise_m: must be in (0, 0.1] (mocap noise, m)");
  }
  if (!(positiveFinite(acceleration_noise_mps2) &&
        acceleration_noise_mps2 <= kMaxAccelerationNoise_mps2)) {
    errors.push_back("acceleration_noise_mps2: must be in (0, 100] (10 g)");
  }
  if (!(vertical_acceleration_noise_mps2 == 0.0 ||
        (positiveFinite(vertical_acceleration_noise_mps2) &&
         vertical_acceleration_noise_mps2 <= kMaxAccelerationNoise_mps2))) {
    errors.push_back("vertical_acceleration_noise_mps2: must be in (0, 100] (or 0: as horizontal)");
  }
  if (!(positiveFinite(max_speed_mps) && max_speed_mps <= kMaxSpeedGate_mps)) {
    errors.push_back("max_speed_mps: must be in (0, 20] (no indoor quadrotor flies faster)");
  }
  if (!(std::isfinite(jump_margin_m) && jump_margin_m >= 0.0 && jump_margin_m <= 1.0)) {
    errors.push_back("jump_margin_m: must be in [0, 1]");
  }
  if (!(positiveFinite(max_gap_s) && max_gap_s <= 1.0)) {
    errors.push_back("max_gap_s: must be in (0, 1]");
  }
  if (!(std::isfinite(max_stamp_lead_s) && max_stamp_lead_s >= 0.0 && max_stamp_lead_s <= 0.5)) {
    errors.push_back("max_stamp_lead_s: must be in [0, 0.5]");
  } else if (positiveFinite(max_gap_s) && max_stamp_lead_s >= max_gap_s) {
    // A pose accepted that far ahead of the last one would restart the filter.
    errors.push_back("max_stamp_lead_s: must be below max_gap_s");
  }
  return errors;
}

StateEstimator::StateEstimator(const StateEstimatorParams& params) : params_(params) { reset(); }

void StateEstimator::reset() {
  has_pose_ = false;
  accepted_since_start_ = 0;
  consecutive_rejections_ = 0;
}

PoseCheck StateEstimator::addPose(double stamp_s, const Eigen::Vector3d& position_m,
                                  const Eigen::Quaterniond& orientation) {
  PoseCheck check = PoseCheck::kAccepted;
  const double q_norm = orientation.norm();
  if (!std::isfinite(stamp_s) || !position_m.allFinite() || !orientation.coeffs().allFinite()) {
    check = PoseCheck::kNonFinite;
  } else if (std::abs(q_norm - 1.0) > 0.1) {
    check = PoseCheck::kBadQuaternion;
  } else if (has_pose_ && stamp_s <= last_stamp_s_) {
    check = PoseCheck::kNotNewer;
  } else if (has_pose_ && stamp_s - last_stamp_s_ <= params_.max_gap_s &&
             (position_m - last_measurement_m_).norm() >
                 params_.max_speed_mps * (stamp_s - last_stamp_s_) + params_.jump_margin_m) {
    check = PoseCheck::kJump;
  }
  if (check != PoseCheck::kAccepted) {
    ++consecutive_rejections_;
    return check;
  }
  consecutive_rejections_ = 0;

  const double r = params_.position_noise_m * params_.position_noise_m;
  const double dt = has_pose_ ? stamp_s - last_stamp_s_ : 0.0;
  if (!has_pose_ || dt > params_.max_gap_s) {
    position_m_ = position_m;
    velocity_mps_.setZero();
    input_acceleration_mps2_.setZero();
    for (Eigen::Matrix2d& p : covariance_) {
      p << r, 0.0, 0.0, kInitialVelocitySigma_mps * kInitialVelocitySigma_mps;
    }
    accepted_since_start_ = 1;
  } else {
    // Predict: x ← F x + G a, P ← F P Fᵀ + Q, discrete white-noise acceleration; a is the input
    // of the previous pose's attitude (zero without tilt_acceleration).
    position_m_ += velocity_mps_ * dt + 0.5 * dt * dt * input_acceleration_mps2_;
    velocity_mps_ += dt * input_acceleration_mps2_;
    Eigen::Matrix2d f;
    f << 1.0, dt, 0.0, 1.0;
    Eigen::Matrix2d process;
    process << 0.25 * dt * dt * dt * dt, 0.5 * dt * dt * dt, 0.5 * dt * dt * dt, dt * dt;
    const Eigen::Vector3d innovation = position_m - position_m_;
    // Axis groups: x and y share covariance_[0] (and one gain), z has covariance_[1].
    const double sigma_xy = params_.acceleration_noise_mps2;
    const double sigma_z = params_.vertical_acceleration_noise_mps2 > 0.0
                               ? params_.vertical_acceleration_noise_mps2
                               : sigma_xy;
    const double sigma_a[2] = {sigma_xy, sigma_z};
    const int first_axis[2] = {0, 2}, end_axis[2] = {2, 3};
    for (int group = 0; group < 2; ++group) {
      // Update with the position measurement (H = [1 0]).
      Eigen::Matrix2d& p = covariance_[group];
      p = f * p * f.transpose() + sigma_a[group] * sigma_a[group] * process;
      const Eigen::Vector2d gain = p.col(0) / (p(0, 0) + r);
      for (int axis = first_axis[group]; axis < end_axis[group]; ++axis) {
        position_m_[axis] += gain(0) * innovation[axis];
        velocity_mps_[axis] += gain(1) * innovation[axis];
      }
      p -= gain * p.row(0);
      p = 0.5 * (p + p.transpose()).eval();
    }
    ++accepted_since_start_;
  }
  const Eigen::Matrix3d rotation = orientation.normalized().toRotationMatrix();
  const Eigen::Vector3d euler = eulerZxyFromRotation(rotation);
  roll_rad_ = euler.x();
  pitch_rad_ = euler.y();
  yaw_rad_ = euler.z();
  tilt_rad_ = tiltAngle(rotation);
  if (params_.tilt_acceleration) input_acceleration_mps2_ = levelFlightAcceleration(rotation);
  last_measurement_m_ = position_m;
  last_stamp_s_ = stamp_s;
  has_pose_ = true;
  return PoseCheck::kAccepted;
}

PoseCheck StateEstimator::addPose(double stamp_s, const Eigen::Vector3d& position_m,
                                  const Eigen::Quaterniond& orientation, double clock_s) {
  // `!(≤)`: a NaN clock rejects too (a NaN stamp is kNonFinite below either way).
  if (std::isfinite(stamp_s) && !(stamp_s <= clock_s + params_.max_stamp_lead_s)) {
    ++consecutive_rejections_;
    return PoseCheck::kAheadOfClock;
  }
  return addPose(stamp_s, position_m, orientation);
}

VehicleState StateEstimator::predict(double t_s) const {
  VehicleState state;
  const double dt = std::isfinite(t_s) ? std::max(0.0, t_s - last_stamp_s_) : 0.0;
  state.position_m = position_m_ + velocity_mps_ * dt + 0.5 * dt * dt * input_acceleration_mps2_;
  state.velocity_mps = velocity_mps_ + dt * input_acceleration_mps2_;
  state.yaw_rad = yaw_rad_;
  state.tilt_rad = tilt_rad_;
  state.roll_rad = roll_rad_;
  state.pitch_rad = pitch_rad_;
  state.attitude_age_s = dt;
  return state;
}

}  // namespace cbf_teleop
