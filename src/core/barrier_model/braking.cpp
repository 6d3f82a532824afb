// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
#include "cbf_teleop/core/barrier_model/braking.h"

#include <algorithm>
#include <cmath>
#include <utility>

namespace cbf_teleop {
namespace {

/// How far a curved wall's normal may turn while a command is in flight (speed·D/R) [rad]. The
/// delay model (CommandHistory) is exact for straight motion; along a curved wall the attitude
/// loop's real response (not a pure delay) turns the delivered acceleration away from the one
/// needed. Measured in the tube (R 0.8 m, D 0.15 s, rammer, 3 seeds): a speed limit of 0.5 m/s
/// left it by 5.9 mm, 0.7 by 10, 0.9 by 20, 1.1 by 25; 0.1 rad gives 0.53 m/s.
constexpr double kMaxWallTurnOverDelay_rad = 0.1;

bool in(double x, double lo, double hi) { return std::isfinite(x) && x >= lo && x <= hi; }

}  // namespace

std::vector<std::string> BrakingModelParams::validate() const {
  std::vector<std::string> errors;
  if (!in(attitude_time_constant_s, 0.01, 0.3)) {
    errors.push_back("vehicle.attitude_time_constant_s: must be in [0.01, 0.3]");
  }
  if (!in(motor_time_constant_s, 0.0, 0.2)) {
    errors.push_back("vehicle.motor_time_constant_s: must be in [0, 0.2]");
  }
  if (!in(radio_latency_s, 0.0, 0.1)) {
    errors.push_back("rectifier.radio_latency_s: must be in [0, 0.1]");
  }
  for (const auto& [value, name] :
       {std::pair<double, const char*>{horizontal_budget_fraction, "horizontal_budget_fraction"},
        {vertical_budget_fraction, "vertical_budget_fraction"}}) {
    if (!(in(value, 0.0, 1.0) && value > 0.0 && value < 1.0)) {
      errors.push_back(std::string("rectifier.braking.") + name + ": must be in (0, 1)");
    }
  }
  const double gains[4] = {horizontal_wall_gain_per_s, horizontal_rate_per_s,
                           vertical_wall_gain_per_s, vertical_rate_per_s};
  const char* names[4] = {"horizontal_wall_gain_per_s", "horizontal_rate_per_s",
                          "vertical_wall_gain_per_s", "vertical_rate_per_s"};
  for (int i = 0; i < 4; ++i) {
    if (!(in(gains[i], 0.0, 100.0) && gains[i] > 0.0)) {
      errors.push_back(std::string("rectifier.braking.") + names[i] + ": must be in (0, 100]");
    }
  }
  for (std::string& e : observer.validate("rectifier.braking.")) errors.push_back(std::move(e));
  return errors;
}

void setUpBrakingBarriers(const BrakingModelParams& p, const AccelerationLimits& limits,
                          std::vector<NamedBarrier>* barriers,
                          std::array<BrakingGains, kMaxBarriers>* gains) {
  const BrakingGains horizontal{p.horizontal_budget_fraction * limits.horizontal_mps2,
                                p.horizontal_wall_gain_per_s, p.horizontal_rate_per_s};
  const int given = static_cast<int>(barriers->size());
  for (int i = 0; i < given; ++i) {
    const NamedBarrier& nb = (*barriers)[i];
    if (nb.vertical) {
      const bool floor = nb.barrier.normal.z() > 0.0;
      (*gains)[i] =
          BrakingGains{p.vertical_budget_fraction * (floor ? limits.up_mps2 : limits.down_mps2),
                       p.vertical_wall_gain_per_s, p.vertical_rate_per_s};
    } else {
      (*gains)[i] = horizontal;
    }
  }
  // A keep-in cylinder's wall curves round the vehicle: flying along it takes v²/R of the budget
  // (the row's vᵀ∇²h·v), which the braking curve does not bound. Limit the speed so that braking
  // at a_b and turning with the wall together stay within g·tan(max tilt), and so that the wall
  // turns little while a command is in flight (kMaxWallTurnOverDelay_rad).
  for (int i = 0; i < given && static_cast<int>(barriers->size()) < kMaxBarriers; ++i) {
    const Barrier& b = (*barriers)[i].barrier;
    if (b.shape != BarrierShape::kVerticalCylinder || b.keep_out) continue;
    const double v_max =
        std::min(curvedWallSpeedLimit(limits.horizontal_mps2, horizontal.braking_mps2, b.radius_m),
                 kMaxWallTurnOverDelay_rad * b.radius_m / p.horizontalDelayS());
    NamedBarrier limit;
    limit.name = (*barriers)[i].name + "/speed_limit";
    limit.barrier = Barrier::horizontalSpeedLimit(v_max, p.horizontal_rate_per_s);
    barriers->push_back(limit);
  }
}

BrakingModel::BrakingModel(const BrakingModelParams& params, const AccelerationLimits& limits,
                           std::vector<NamedBarrier>* barriers)
    : params_(params), observer_(params.observer) {
  setUpBrakingBarriers(params_, limits, barriers, &gains_);
  prediction_.horizon_xy_s = params_.horizontalDelayS();
  prediction_.horizon_z_s = params_.verticalDelayS();
}

void BrakingModel::reset() {
  history_.reset();
  observer_.reset();
}

const BarrierPrediction& BrakingModel::predict(double t_s, const VehicleState& state,
                                               double yaw_rate_radps) {
  const double d_xy = prediction_.horizon_xy_s;
  const double d_z = prediction_.horizon_z_s;
  // What the estimate says the vehicle did, minus what the delayed commands made it do. A
  // coasting state is the model's own prediction: nothing to learn from, and its velocity must
  // not be differenced with one from before the gap.
  if (state.coasting) {
    observer_.restart();
  } else {
    observer_.update(t_s, state.velocity_mps, history_.actingAt(t_s, d_xy, d_z));
  }
  BarrierPrediction& p = prediction_;
  p.yaw_rad = state.yaw_rad;
  p.yaw_rate_radps = yaw_rate_radps;
  p.disturbance_mps2 = observer_.bias();
  // Predictor feedback: where the commands already sent take the vehicle once they have all
  // arrived; the command of this step acts there without delay (CommandHistory).
  history_.predict(t_s, d_xy, d_z, state.position_m, state.velocity_mps, &p.position_m,
                   &p.velocity_mps);
  // The bias acts over the whole horizon on top of the commands.
  const Eigen::Vector3d horizon(d_xy, d_xy, d_z);
  p.position_m += 0.5 * p.disturbance_mps2.cwiseProduct(horizon).cwiseProduct(horizon);
  p.velocity_mps += p.disturbance_mps2.cwiseProduct(horizon);
  return p;
}

BarrierRows BrakingModel::rows(int index, const NamedBarrier& barrier, const VehicleState& state,
                               double margin_m) const {
  BarrierRows out;
  const Eigen::Vector3d& d = prediction_.disturbance_mps2;
  if (barrier.barrier.shape == BarrierShape::kHorizontalSpeed) {
    out.count = 1;
    out.row[0] = speedLimitRow(barrier.barrier, prediction_.velocity_mps);
  } else {
    out.count = 2;
    out.row[0] = brakingRow(evaluateBarrier(barrier.barrier, prediction_.position_m, margin_m),
                            prediction_.velocity_mps, gains_[index]);
    // The predictor makes the state D ahead safe; where the delay model is not exact (the
    // attitude loop is no pure delay) the path to it can dip across a curved zero set (a
    // vehicle sliding along the obstacle at 0.9 m/s was 2.4 cm inside it with the predicted
    // state on its surface). The same barrier at the state now bounds that (2.1 mm).
    out.row[1] = brakingRow(evaluateBarrier(barrier.barrier, state.position_m, margin_m),
                            state.velocity_mps, gains_[index]);
  }
  // The vehicle's acceleration is û + d̂: a·(û + d̂) ≤ b.
  for (int k = 0; k < out.count; ++k) out.row[k].b -= out.row[k].a.dot(d);
  return out;
}

void BrakingModel::commandSent(double t_s, const Eigen::Vector3d& u_hat_mps2,
                               const CrazyflieCommand& /*command*/) {
  history_.push(t_s, u_hat_mps2);
}

}  // namespace cbf_teleop
