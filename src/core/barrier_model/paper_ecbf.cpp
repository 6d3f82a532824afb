// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
#include "cbf_teleop/core/barrier_model/paper_ecbf.h"

#include <algorithm>

namespace cbf_teleop {

PaperEcbfModel::PaperEcbfModel(double attitude_lag_compensation_s)
    : lag_s_(attitude_lag_compensation_s) {
  prediction_.horizon_xy_s = lag_s_;
  prediction_.horizon_z_s = lag_s_;
}

void PaperEcbfModel::reset() {
  last_u_hat_mps2_.setZero();
  lagged_accel_xy_mps2_.setZero();
  has_last_step_ = false;
}

const BarrierPrediction& PaperEcbfModel::predict(double t_s, const VehicleState& state,
                                                 double yaw_rate_radps) {
  if (lag_s_ > 0.0 && has_last_step_ && t_s > last_step_s_) {
    const double alpha = std::min(1.0, (t_s - last_step_s_) / lag_s_);
    lagged_accel_xy_mps2_ += alpha * (last_u_hat_mps2_.head<2>() - lagged_accel_xy_mps2_);
  }
  has_last_step_ = true;
  last_step_s_ = t_s;
  BarrierPrediction& p = prediction_;
  p.yaw_rad = state.yaw_rad;
  p.yaw_rate_radps = yaw_rate_radps;
  p.position_m = state.position_m + state.velocity_mps * lag_s_;
  p.position_m.head<2>() += 0.5 * lagged_accel_xy_mps2_ * lag_s_ * lag_s_;
  p.position_m.z() = state.position_m.z();
  p.velocity_mps = state.velocity_mps;
  p.velocity_mps.head<2>() += lagged_accel_xy_mps2_ * lag_s_;
  return p;
}

BarrierRows PaperEcbfModel::rows(int /*index*/, const NamedBarrier& barrier,
                                 const VehicleState& /*state*/, double margin_m) const {
  BarrierRows out;
  out.count = 1;
  if (barrier.barrier.shape == BarrierShape::kHorizontalSpeed) {
    out.row[0] = speedLimitRow(barrier.barrier, prediction_.velocity_mps);
  } else {
    out.row[0] = ecbfRow(evaluateBarrier(barrier.barrier, prediction_.position_m, margin_m),
                         prediction_.velocity_mps, barrier.gains);
  }
  return out;
}

void PaperEcbfModel::commandSent(double /*t_s*/, const Eigen::Vector3d& u_hat_mps2,
                                 const CrazyflieCommand& /*command*/) {
  last_u_hat_mps2_ = u_hat_mps2;
}

}  // namespace cbf_teleop
