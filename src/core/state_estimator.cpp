// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
#include "cbf_teleop/core/state_estimator.h"

#include <algorithm>
#include <cmath>

#include "cbf_teleop/core/angles.h"
#include "cbf_teleop/core/attitude_map.h"
#include "cbf_teleop/core/param_range.h"
#include "cbf_teleop/core/yaw_hold.h"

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
    case PoseCheck::kOrientationJump:
      return "orientation jump no vehicle can make";
  }
  return "unknown";
}

std::vector<std::string> StateEstimatorParams::validate() const {
  // Upper bounds from physics: beyond them the filter no longer filters (a σ of metres trusts
  // no pose, so the estimator never settles and the vehicle never arms) and the jump gate no
  // longer gates (1e300 m/s fuses a 100 m mocap glitch). Each is generous for any indoor
  // quadrotor with a mocap system.
  std::vector<std::string> errors;
  checkRange("position_noise_m", position_noise_m, openClosedRange(0.0, kMaxPositionNoise_m),
             &errors, "mocap noise, m");
  const ParamRange acceleration_noise = openClosedRange(0.0, kMaxAccelerationNoise_mps2);
  checkRange("acceleration_noise_mps2", acceleration_noise_mps2, acceleration_noise, &errors,
             "10 g");
  if (vertical_acceleration_noise_mps2 != 0.0) {
    checkRange("vertical_acceleration_noise_mps2", vertical_acceleration_noise_mps2,
               acceleration_noise, &errors, "or 0: as horizontal");
  }
  checkRange("max_speed_mps", max_speed_mps, openClosedRange(0.0, kMaxSpeedGate_mps), &errors,
             "no indoor quadrotor flies faster");
  checkRange("jump_margin_m", jump_margin_m, closedRange(0.0, 1.0), &errors);
  checkRange("max_rotation_rate_dps", max_rotation_rate_radps,
             openClosedRange(0.0, kMaxRotationRateGate_radps).shownIn(kRadToDeg, ""), &errors);
  checkRange("rotation_jump_margin_deg", rotation_jump_margin_rad,
             closedRange(0.0, kPi).shownIn(kRadToDeg, ""), &errors);
  checkRange("max_gap_s", max_gap_s, openClosedRange(0.0, 1.0), &errors);
  if (!positiveFinite(coast_after_s)) {
    errors.push_back("coast_after_s: must be finite and > 0");
  } else if (positiveFinite(max_gap_s) && coast_after_s > max_gap_s) {
    // A coast longer than the gap that restarts the filter would never be fused.
    errors.push_back("coast_after_s: must be <= max_gap_s");
  }
  checkRange("coast_acceleration_error_mps2", coast_acceleration_error_mps2, closedRange(0.0, 20.0),
             &errors);
  if (checkRange("max_stamp_lead_s", max_stamp_lead_s, closedRange(0.0, 0.5), &errors) &&
      positiveFinite(max_gap_s) && max_stamp_lead_s >= max_gap_s) {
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
  input_head_ = 0;
  input_count_ = 0;
}

void StateEstimator::addModelInput(double t_s, const VehicleModelInput& model) {
  if (!std::isfinite(t_s) || !model.acceleration_mps2.allFinite() ||
      !std::isfinite(model.tilt_rad) || !std::isfinite(model.yaw_rate_radps)) {
    return;
  }
  if (input_count_ > 0) {
    ModelInput& newest = inputs_[(input_head_ + input_count_ - 1) % kModelInputCapacity];
    if (t_s < newest.t_s) return;
    if (t_s == newest.t_s) {
      newest = ModelInput{t_s, model};
      return;
    }
  }
  if (input_count_ == kModelInputCapacity) {
    input_head_ = (input_head_ + 1) % kModelInputCapacity;
    --input_count_;
  }
  inputs_[(input_head_ + input_count_) % kModelInputCapacity] = ModelInput{t_s, model};
  ++input_count_;
}

int StateEstimator::inputActingAt(double t_s) const {
  int i = input_count_ - 1;
  while (i >= 0 && input(i).t_s > t_s) --i;
  return i;
}

void StateEstimator::dropInputsBefore(double t_s) {
  const int acting = inputActingAt(t_s);
  if (acting <= 0) return;
  input_head_ = (input_head_ + acting) % kModelInputCapacity;
  input_count_ -= acting;
}

double StateEstimator::coastMarginM(double age_s) const {
  if (!(age_s > params_.coast_after_s)) return 0.0;
  const double coast_s = age_s - params_.coast_after_s;
  return 0.5 * params_.coast_acceleration_error_mps2 * coast_s * coast_s;
}

void StateEstimator::coast(double from_s, double to_s, Eigen::Vector3d* position_m,
                           Eigen::Vector3d* velocity_mps) const {
  Eigen::Vector3d& p = *position_m;
  Eigen::Vector3d& v = *velocity_mps;
  const auto carry = [&p, &v](const Eigen::Vector3d& a, double dt) {
    p += v * dt + 0.5 * dt * dt * a;
    v += dt * a;
  };
  // The latest attitude is the best guess of the acceleration for as long as a pose may be late.
  double t = std::min(to_s, from_s + params_.coast_after_s);
  carry(input_acceleration_mps2_, t - from_s);
  // Then the model: each input acts from its time to the next one's (the latest attitude's
  // acceleration before the first one).
  for (int i = inputActingAt(t); t < to_s; ++i) {
    const Eigen::Vector3d& a = i >= 0 ? input(i).model.acceleration_mps2 : input_acceleration_mps2_;
    const double end = i + 1 < input_count_ ? std::min(to_s, input(i + 1).t_s) : to_s;
    carry(a, end - t);
    t = end;
  }
}

double StateEstimator::coastYawRad(double from_s, double to_s) const {
  double yaw_rad = 0.0;
  double t = from_s;
  for (int i = inputActingAt(t); t < to_s; ++i) {
    const double end = i + 1 < input_count_ ? std::min(to_s, input(i + 1).t_s) : to_s;
    if (i >= 0) yaw_rad += input(i).model.yaw_rate_radps * (end - t);
    t = end;
  }
  return yaw_rad;
}

bool StateEstimator::rotationJump(const Eigen::Quaterniond& orientation, double dt_s) const {
  // The angle of the rotation from the last accepted orientation to this one, in [0, π]
  // (q and −q are the same rotation).
  const double cos_half = std::min(1.0, std::fabs(last_orientation_.dot(orientation.normalized())));
  const double angle_rad = 2.0 * std::acos(cos_half);
  return angle_rad > params_.max_rotation_rate_radps * dt_s + params_.rotation_jump_margin_rad;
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
  } else if (has_pose_ && stamp_s - last_stamp_s_ <= params_.max_gap_s &&
             rotationJump(orientation, stamp_s - last_stamp_s_)) {
    check = PoseCheck::kOrientationJump;
  }
  if (check != PoseCheck::kAccepted) {
    ++consecutive_rejections_;
    return check;
  }
  consecutive_rejections_ = 0;

  const double r = params_.position_noise_m * params_.position_noise_m;
  const double dt = has_pose_ ? stamp_s - last_stamp_s_ : 0.0;
  if (!has_pose_ || dt > params_.max_gap_s) {
    // A fresh start: a coast that long is no prior (and a node that restarts its filter then
    // flies the same whatever it flew before the gap).
    velocity_mps_.setZero();
    position_m_ = position_m;
    input_acceleration_mps2_.setZero();
    for (Eigen::Matrix2d& p : covariance_) {
      p << r, 0.0, 0.0, kInitialVelocitySigma_mps * kInitialVelocitySigma_mps;
    }
    accepted_since_start_ = 1;
  } else {
    // Predict: x ← F x + G a, P ← F P Fᵀ + Q, discrete white-noise acceleration; a is the input
    // of the previous pose's attitude (zero without tilt_acceleration), and the model's beyond
    // coast_after_s of a gap.
    if (dt > params_.coast_after_s) {
      coast(last_stamp_s_, stamp_s, &position_m_, &velocity_mps_);
    } else {
      position_m_ += velocity_mps_ * dt + 0.5 * dt * dt * input_acceleration_mps2_;
      velocity_mps_ += dt * input_acceleration_mps2_;
    }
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
  last_orientation_ = orientation.normalized();
  const Eigen::Matrix3d rotation = last_orientation_.toRotationMatrix();
  const Eigen::Vector3d euler = eulerZxyFromRotation(rotation);
  roll_rad_ = euler.x();
  pitch_rad_ = euler.y();
  yaw_rad_ = euler.z();
  tilt_rad_ = tiltAngle(rotation);
  if (params_.tilt_acceleration) input_acceleration_mps2_ = levelFlightAcceleration(rotation);
  last_measurement_m_ = position_m;
  last_stamp_s_ = stamp_s;
  has_pose_ = true;
  dropInputsBefore(stamp_s);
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
  state.yaw_rad = yaw_rad_;
  state.tilt_rad = tilt_rad_;
  state.roll_rad = roll_rad_;
  state.pitch_rad = pitch_rad_;
  state.attitude_age_s = dt;
  if (dt <= params_.coast_after_s) {
    state.position_m = position_m_ + velocity_mps_ * dt + 0.5 * dt * dt * input_acceleration_mps2_;
    state.velocity_mps = velocity_mps_ + dt * input_acceleration_mps2_;
    return state;
  }
  state.position_m = position_m_;
  state.velocity_mps = velocity_mps_;
  coast(last_stamp_s_, last_stamp_s_ + dt, &state.position_m, &state.velocity_mps);
  const int acting = inputActingAt(last_stamp_s_ + dt);
  if (acting >= 0 && input(acting).t_s > last_stamp_s_)
    state.tilt_rad = input(acting).model.tilt_rad;
  state.yaw_rad = wrapToPi(yaw_rad_ + coastYawRad(last_stamp_s_, last_stamp_s_ + dt));
  state.coasting = true;
  state.barrier_margin_m = coastMarginM(dt);
  return state;
}

}  // namespace cbf_teleop
