// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
#include "cbf_teleop/core/disturbance_observer.h"

#include <algorithm>
#include <cmath>

#include "cbf_teleop/core/attitude_map.h"
#include "cbf_teleop/core/param_range.h"

namespace cbf_teleop {
std::vector<std::string> DisturbanceObserverParams::validate(const std::string& prefix) const {
  std::vector<std::string> errors;
  const double t = time_constant_s;
  if (!(std::isfinite(t) && (t == 0.0 || (t >= 0.05 && t <= 10.0)))) {
    errors.push_back(prefix + "disturbance_time_constant_s: must be 0 or in [0.05, 10]");
  }
  checkRange(prefix + "max_disturbance_mps2", max_mps2, closedRange(0.0, 5.0), &errors);
  return errors;
}

void DisturbanceObserver::update(double t_s, const Eigen::Vector3d& velocity_mps,
                                 const Eigen::Vector3d& modelled_mps2) {
  if (params_.time_constant_s <= 0.0) return;
  if (started_ && !(t_s > t_s_)) return;
  if (started_) {
    const double dt = t_s - t_s_;
    const Eigen::Vector3d measured = (velocity_mps - velocity_mps_) / dt;
    const double gain = std::min(1.0, dt / params_.time_constant_s);
    bias_mps2_ += gain * (measured - modelled_mps2 - bias_mps2_);
    bias_mps2_ = bias_mps2_.cwiseMax(-params_.max_mps2).cwiseMin(params_.max_mps2);
  }
  velocity_mps_ = velocity_mps;
  t_s_ = t_s;
  started_ = true;
}

std::vector<std::string> VehicleObserverParams::validate(const std::string& prefix) const {
  std::vector<std::string> errors = bias.validate(prefix);
  checkRange(prefix + "thrust_scale_time_constant_s", thrust_scale_time_constant_s,
             closedRange(0.05, 10.0), &errors);
  checkRange(prefix + "thrust_scale_range", thrust_scale_range, openRange(0.0, 1.0), &errors);
  return errors;
}

void VehicleObserver::reset() {
  thrust_scale_ = 1.0;
  world_bias_mps2_.setZero();
  body_bias_mps2_.setZero();
  started_ = false;
  learned_s_ = 0.0;
}

Eigen::Vector3d VehicleObserver::bias(double yaw_rad) const {
  const double c = std::cos(yaw_rad), s = std::sin(yaw_rad);
  const Eigen::Vector2d& b = body_bias_mps2_;
  const Eigen::Vector2d d =
      world_bias_mps2_ + Eigen::Vector2d(c * b.x() - s * b.y(), s * b.x() + c * b.y());
  return Eigen::Vector3d(d.x(), d.y(), 0.0);
}

void VehicleObserver::update(double t_s, const Eigen::Vector3d& velocity_mps, double yaw_rad,
                             const Eigen::Vector3d& specific_thrust_mps2) {
  if (started_ && !(t_s > t_s_)) return;
  if (started_) {
    const double dt = t_s - t_s_;
    const Eigen::Vector3d measured = (velocity_mps - velocity_mps_) / dt;
    const Eigen::Vector3d& f = specific_thrust_mps2;
    if (f.z() >= 0.5 * kGravity_mps2) {
      const double gain = std::min(1.0, dt / params_.thrust_scale_time_constant_s);
      thrust_scale_ += gain * ((measured.z() + kGravity_mps2) / f.z() - thrust_scale_);
      const double range = params_.thrust_scale_range;
      thrust_scale_ = std::clamp(thrust_scale_, 1.0 - range, 1.0 + range);
      learned_s_ += dt;
    }
    if (params_.bias.time_constant_s > 0.0) {
      const double half_gain = 0.5 * std::min(1.0, dt / params_.bias.time_constant_s);
      const Eigen::Vector2d e =
          measured.head<2>() - thrust_scale_ * f.head<2>() - bias(yaw_rad).head<2>();
      const double c = std::cos(yaw_rad), s = std::sin(yaw_rad);
      const double d_max = params_.bias.max_mps2;
      world_bias_mps2_ = (world_bias_mps2_ + half_gain * e).cwiseMax(-d_max).cwiseMin(d_max);
      body_bias_mps2_ = (body_bias_mps2_ +
                         half_gain * Eigen::Vector2d(c * e.x() + s * e.y(), -s * e.x() + c * e.y()))
                            .cwiseMax(-d_max)
                            .cwiseMin(d_max);
    }
  }
  velocity_mps_ = velocity_mps;
  t_s_ = t_s;
  started_ = true;
}

}  // namespace cbf_teleop
