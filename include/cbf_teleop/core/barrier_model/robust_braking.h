// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
#pragma once

#include <Eigen/Core>

#include <array>
#include <string>
#include <vector>

#include "cbf_teleop/core/attitude_lag.h"
#include "cbf_teleop/core/barrier.h"
#include "cbf_teleop/core/barrier_model/barrier_model.h"
#include "cbf_teleop/core/barrier_model/braking.h"
#include "cbf_teleop/core/constraint_set.h"
#include "cbf_teleop/core/disturbance_observer.h"
#include "cbf_teleop/core/thrust_map.h"

namespace cbf_teleop {

/// What BarrierModelKind::kRobustBraking adds to BrakingModelParams (which it shares: the time
/// constants, the radio latency, the braking budgets and gains, the bias observer).
struct RobustBrakingParams {
  /// The attitude loop's dead time θ [s] (vehicle file; identify_vehicle), in [0, 0.1].
  double attitude_dead_time_s = 0.0;
  /// The yaw-rate loop's time constant [s] (vehicle file), in [0, 0.3].
  double yaw_rate_time_constant_s = 0.0;
  /// The prediction takes the attitude loop and the motors this fraction slower than
  /// configured, in [0, 1] (the envelope of a vehicle that is not the one identified).
  double time_constant_uncertainty = 0.0;
  /// ... and the dead time this much longer [s], in [0, 0.05] (a latency configured this far
  /// off).
  double latency_uncertainty_s = 0.0;
  /// The robust margin μ [m/s²] subtracted from every horizontal (vertical) braking row near its
  /// zero set, each in [0, 5]: the acceleration error the model may still make there (sized
  /// from the error budget). An error up to μ then leaves the vehicle inside; pushing against a
  /// wall it stands off about μ/(α·k).
  double horizontal_margin_mps2 = 0.0;
  double vertical_margin_mps2 = 0.0;
  /// The margin is whole where the predicted h ≤ this [m] and fades linearly to none at twice
  /// it, in (0, 5]: flight away from the walls is untouched.
  double margin_band_m = 0.0;
  /// While a horizontal barrier is within yaw_cap_distance_m (in [0, 5]) of where its braking
  /// curve starts for the speed the vehicle approaches it at (h now < brakingHeight() + this),
  /// the yaw rate sent is capped at this [rad/s], in (0, 2π]: what the heading prediction is good
  /// for. A heading mispredicted by δψ turns the realised acceleration a by a·δψ; with the lag
  /// known to ±u·τ the heading errs by ψ̇·u·τ, so a cap of μ/(g·tan θ_max·u·τ) keeps that error
  /// within the margin μ (60°/s for μ = 0.3 m/s², 30°, u = 0.3, τ = 0.15 s).
  double max_yaw_rate_near_walls_radps = 0.0;
  double yaw_cap_distance_m = 0.0;
  /// The thrust scale's low-pass time constant [s], in [0.05, 10], and the range it is kept in,
  /// 1 ± thrust_scale_range, in (0, 1). Until it has learned for a few time constants the limits
  /// count on ŝ·(1 − thrust_scale_range·e^(−learned/T)) only (a vertical margin that fades as it
  /// converges).
  double thrust_scale_time_constant_s = 0.0;
  double thrust_scale_range = 0.0;
  /// Touchdown barrier: the vehicle may meet the ground it took off from (its height at the
  /// first step after arming) at this descent speed at most [m/s], in (0, 1]: a fall before the
  /// floor of the set is reached (or below it) is braked like any floor.
  double touchdown_speed_mps = 0.0;

  /// Every violated rule as "key: rule" (empty when valid), keys as in the YAML files.
  std::vector<std::string> validate() const;
};

/// The vehicle as configured, for the braking budgets (see AccelerationLimits).
struct ConfiguredVehicle {
  double mass_kg = 0.0;
  double thrust_min_n = 0.0;  ///< At pwm_min [N].
  double thrust_max_n = 0.0;  ///< At pwm_max [N].
  double max_tilt_rad = 0.0;
  ThrustMapParams thrust_map;
};

/// BarrierModelKind::kRobustBraking (see BarrierModelKind). Every braking row of BrakingModel
/// (the predicted state and the state now, derived speed limits), judged at the state the
/// LagPredictor gives from the measured attitude over the horizon r + θ' + τ' (x, y) and
/// r + τ_m' (z), with θ' = θ + latency_uncertainty_s, τ' = τ·(1 + time_constant_uncertainty):
/// the slowest vehicle the configuration allows, so a wrong guess errs on the safe side. The
/// vehicle's acceleration is modelled as ŝ·(what the command asks) + d̂ (VehicleObserver, fed by
/// the measured attitude); û is realised at the predicted heading; rows near the zero set lose
/// μ·σ(h) (RobustBrakingParams). Adds a "touchdown" barrier (a floor at the height it armed at)
/// after the given ones.
class RobustBrakingModel final : public BarrierModel {
 public:
  /// Preconditions: both params validate, vehicle > 0, barriers from buildBarriers(). Appends
  /// the speed limits (setUpBrakingBarriers()) and "touchdown" to *barriers while there is room.
  RobustBrakingModel(const BrakingModelParams& braking, const RobustBrakingParams& robust,
                     const ConfiguredVehicle& vehicle, std::vector<NamedBarrier>* barriers);

  void reset() override;
  const BarrierPrediction& predict(double t_s, const VehicleState& state,
                                   double yaw_rate_radps) override;
  BarrierRows rows(int index, const NamedBarrier& barrier, const VehicleState& state,
                   double margin_m) const override;
  void commandSent(double t_s, const Eigen::Vector3d& u_hat_mps2,
                   const CrazyflieCommand& command) override;

  /// The horizons [s] of the prediction (x, y and z).
  double horizonXyS() const { return horizon_xy_s_; }
  double horizonZS() const { return horizon_z_s_; }

 private:
  /// The gains of barrier `index` now (a floor's up budget follows the thrust scale).
  BrakingGains gainsNow(int index) const;
  /// The lag's braking row (brakingLagRow()) of barrier `index` at the prediction, with the
  /// disturbance and the robust margin in it.
  EcbfRow row(const BarrierValue& value, int index) const;

  BrakingModelParams braking_;
  RobustBrakingParams robust_;
  ConfiguredVehicle vehicle_;
  std::array<BrakingGains, kMaxBarriers> gains_{};
  std::array<bool, kMaxBarriers> floor_{};  ///< A vertical barrier whose safe side is up.
  const std::vector<NamedBarrier>* barriers_;
  int touchdown_index_ = -1;
  LagTiming timing_;  ///< As configured (the thrust acting now).
  LagTiming worst_;   ///< The slowest allowed (the prediction).
  double horizon_xy_s_ = 0.0;
  double horizon_z_s_ = 0.0;
  LagPredictor lag_;
  VehicleObserver observer_;
  BarrierPrediction prediction_;
  Eigen::Vector3d acceleration_mps2_ = Eigen::Vector3d::Zero();  ///< At the prediction.
  double up_budget_mps2_ = 0.0;                                  ///< a_b of floors at this step.
  bool has_ground_ = false;
  bool on_ground_ = false;  ///< On the ground at this step's estimate: sent level.
  bool standing_ = false;   ///< ... and standing on it: no touchdown floor.
  double ground_z_m_ = 0.0;
  Barrier touchdown_;
};

}  // namespace cbf_teleop
