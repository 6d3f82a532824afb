// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
#include "cbf_teleop/core/disturbance_observer.h"

#include <algorithm>
#include <cmath>

namespace cbf_teleop {

std::vector<std::string> DisturbanceObserverParams::validate(const std::string& prefix) const {
  std::vector<std::string> errors;
  const double t = time_constant_s;
  if (!(std::isfinite(t) && (t == 0.0 || (t >= 0.05 && t <= 10.0)))) {
    errors.push_back(prefix + "disturbance_time_constant_s: must be 0 or in [0.05, 10]");
  }
  if (!(std::isfinite(max_mps2) && max_mps2 >= 0.0 && max_mps2 <= 5.0)) {
    errors.push_back(prefix + "max_disturbance_mps2: must be in [0, 5]");
  }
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

}  // namespace cbf_teleop
