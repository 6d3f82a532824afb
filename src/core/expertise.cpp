// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
#include "cbf_teleop/core/expertise.h"

#include <cmath>

namespace cbf_teleop {

bool ExpertiseAccumulator::add(double t_s, const AttitudeThrust& pilot,
                               const AttitudeThrust& rectified, const Eigen::Vector3d& u_mps2,
                               const Eigen::Vector3d& u_hat_mps2) {
  Expertise squares;
  squares.roll_rad2 = std::pow(rectified.roll_rad - pilot.roll_rad, 2);
  squares.pitch_rad2 = std::pow(rectified.pitch_rad - pilot.pitch_rad, 2);
  squares.thrust_n2 = std::pow(rectified.thrust_n - pilot.thrust_n, 2);
  squares.acceleration_m2ps4 = (u_hat_mps2 - u_mps2).squaredNorm();
  if (!std::isfinite(t_s) || !std::isfinite(squares.roll_rad2) ||
      !std::isfinite(squares.pitch_rad2) || !std::isfinite(squares.thrust_n2) ||
      !std::isfinite(squares.acceleration_m2ps4) || (started_ && t_s <= t_last_s_)) {
    return false;
  }
  if (!started_) {
    started_ = true;
    t_first_s_ = t_s;
  } else {
    const double dt = t_s - t_last_s_;
    integral_.roll_rad2 += last_squares_.roll_rad2 * dt;
    integral_.pitch_rad2 += last_squares_.pitch_rad2 * dt;
    integral_.thrust_n2 += last_squares_.thrust_n2 * dt;
    integral_.acceleration_m2ps4 += last_squares_.acceleration_m2ps4 * dt;
  }
  t_last_s_ = t_s;
  last_squares_ = squares;
  return true;
}

Expertise ExpertiseAccumulator::value() const {
  Expertise e;
  e.duration_s = started_ ? t_last_s_ - t_first_s_ : 0.0;
  if (e.duration_s <= 0.0) return e;
  e.roll_rad2 = integral_.roll_rad2 / e.duration_s;
  e.pitch_rad2 = integral_.pitch_rad2 / e.duration_s;
  e.thrust_n2 = integral_.thrust_n2 / e.duration_s;
  e.acceleration_m2ps4 = integral_.acceleration_m2ps4 / e.duration_s;
  return e;
}

}  // namespace cbf_teleop
