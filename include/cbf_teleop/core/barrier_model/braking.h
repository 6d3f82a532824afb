// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
#pragma once

#include <Eigen/Core>

#include <array>
#include <string>
#include <vector>

#include "cbf_teleop/core/barrier.h"
#include "cbf_teleop/core/barrier_model/barrier_model.h"
#include "cbf_teleop/core/command_history.h"
#include "cbf_teleop/core/constraint_set.h"
#include "cbf_teleop/core/disturbance_observer.h"

namespace cbf_teleop {

/// The vehicle's timing and the tuning of the braking barrier models. Horizontal barriers are
/// the walls, the tube, spheres and obstacles; vertical ones the floor and ceiling half-spaces
/// (as PoleConfig splits them).
struct BrakingModelParams {
  /// The attitude loop's time constant τ [s] (63 % of a step; vehicle file), in [0.01, 0.3]:
  /// modelled as a pure delay of the horizontal acceleration.
  double attitude_time_constant_s = 0.0;
  /// The motors' time constant [s] (vehicle file), in [0, 0.2]: the vertical delay.
  double motor_time_constant_s = 0.0;
  /// cmd_vel → vehicle [s], in [0, 0.1]: crazyflie_ros and the radio, added to both delays.
  double radio_latency_s = 0.0;
  /// a_b of horizontal barriers as a fraction β_h of g·tan(max tilt), in (0, 1).
  double horizontal_budget_fraction = 0.0;
  /// a_b of the floor and ceiling as a fraction β_v of what the thrust range gives at the tilt
  /// limit, up F_max·cos(max tilt)/m − g and down g − F_min/m, in (0, 1). A vehicle heavier
  /// than m, or with less thrust than the map says, has less: with 15 % more mass the up budget
  /// at 30° falls from 4.8 to 2.9 m/s², so β_v must stay below 0.6 to hold the floor.
  double vertical_budget_fraction = 0.0;
  double horizontal_wall_gain_per_s = 0.0;  ///< k of BrakingGains for horizontal barriers, > 0.
  double horizontal_rate_per_s = 0.0;       ///< α of BrakingGains (and of the speed limits), > 0.
  double vertical_wall_gain_per_s = 0.0;    ///< k for the floor and ceiling, > 0.
  double vertical_rate_per_s = 0.0;         ///< α for the floor and ceiling, > 0.
  /// The disturbance observer (rectifier.braking.disturbance_time_constant_s and
  /// max_disturbance_mps2): a heavier vehicle, a thrust map that is off, trim and steady wind.
  DisturbanceObserverParams observer;

  /// The delay D [s] of x and y: radio latency + attitude time constant.
  double horizontalDelayS() const { return radio_latency_s + attitude_time_constant_s; }
  /// The delay D [s] of z: radio latency + motor time constant.
  double verticalDelayS() const { return radio_latency_s + motor_time_constant_s; }

  /// Every violated rule as "key: rule" (empty when valid), keys as in the YAML files.
  std::vector<std::string> validate() const;
};

/// What the vehicle's input limits allow, for the braking budgets a_b [m/s²]: horizontally
/// g·tan(max tilt), up F_max·cos(max tilt)/m − g, down g − F_min/m (each > 0).
struct AccelerationLimits {
  double horizontal_mps2 = 0.0;
  double up_mps2 = 0.0;
  double down_mps2 = 0.0;
};

/// BarrierModelKind::kBraking: the braking barrier of BrakingGains on the state predicted over
/// the delay with the commands in flight (CommandHistory) and, as a second row, on the state now
/// (which bounds how far the path to the predicted state dips across a curved zero set where the
/// delay model is not exact), a_b a fraction of what the tilt and thrust limits give, an additive
/// DisturbanceObserver fed with the command acting under the delay model, and a speed limit for
/// every keep-in cylinder: min(curvedWallSpeedLimit(), 0.1·R/D), the latter keeping the wall's
/// turn over the delay D small (0.53 m/s for the paper's tube).
class BrakingModel final : public BarrierModel {
 public:
  /// Preconditions: params.validate() is empty, limits > 0, barriers from buildBarriers(). A
  /// speed limit "<name>/speed_limit" is appended to *barriers for every keep-in cylinder while
  /// there is room for it (kMaxBarriers). Start-up only: allocates.
  BrakingModel(const BrakingModelParams& params, const AccelerationLimits& limits,
               std::vector<NamedBarrier>* barriers);

  void reset() override;
  const BarrierPrediction& predict(double t_s, const VehicleState& state,
                                   double yaw_rate_radps) override;
  BarrierRows rows(int index, const NamedBarrier& barrier, const VehicleState& state,
                   double margin_m) const override;
  void commandSent(double t_s, const Eigen::Vector3d& u_hat_mps2,
                   const CrazyflieCommand& command) override;

  /// The gains of barrier `index` (of the barriers after construction).
  const BrakingGains& gains(int index) const { return gains_[index]; }

 private:
  BrakingModelParams params_;
  std::array<BrakingGains, kMaxBarriers> gains_{};
  CommandHistory history_;  ///< û sent.
  DisturbanceObserver observer_;
  BarrierPrediction prediction_;
};

/// The braking gains of every barrier in `barriers` (a_b from `limits` and the budget
/// fractions, k and α by direction) and, appended to *barriers while there is room, the speed
/// limit of every keep-in cylinder (see BrakingModel). Start-up only: allocates.
void setUpBrakingBarriers(const BrakingModelParams& params, const AccelerationLimits& limits,
                          std::vector<NamedBarrier>* barriers,
                          std::array<BrakingGains, kMaxBarriers>* gains);

}  // namespace cbf_teleop
