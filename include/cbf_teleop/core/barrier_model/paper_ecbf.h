// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
#pragma once

#include <Eigen/Core>

#include "cbf_teleop/core/barrier_model/barrier_model.h"

namespace cbf_teleop {

/// BarrierModelKind::kPaperEcbf: eq. (10) for the double integrator (9), with each barrier's
/// EcbfGains (NamedBarrier::gains), judged attitude_lag_compensation_s ahead: the position moves
/// with the velocity, horizontally also with the rectified acceleration passed through a
/// first-order lag of that time constant (what the vehicle is producing); the vertical position
/// is not moved. Predicting with the raw last û instead closes an algebraic loop through the
/// rows that is unstable for fast poles. A lag of 0 is the paper's instantaneous model.
class PaperEcbfModel final : public BarrierModel {
 public:
  /// Precondition: lag_s in [0, 0.5] (RectifierParams::validate()).
  explicit PaperEcbfModel(double attitude_lag_compensation_s);

  void reset() override;
  const BarrierPrediction& predict(double t_s, const VehicleState& state,
                                   double yaw_rate_radps) override;
  BarrierRows rows(int index, const NamedBarrier& barrier, const VehicleState& state,
                   double margin_m) const override;
  void commandSent(double t_s, const Eigen::Vector3d& u_hat_mps2,
                   const CrazyflieCommand& command) override;

 private:
  double lag_s_;
  BarrierPrediction prediction_;
  Eigen::Vector3d last_u_hat_mps2_ = Eigen::Vector3d::Zero();
  Eigen::Vector2d lagged_accel_xy_mps2_ = Eigen::Vector2d::Zero();  ///< û_xy through the lag.
  bool has_last_step_ = false;
  double last_step_s_ = 0.0;
};

}  // namespace cbf_teleop
