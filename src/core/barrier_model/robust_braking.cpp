// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
#include "cbf_teleop/core/barrier_model/robust_braking.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "cbf_teleop/core/angles.h"
#include "cbf_teleop/core/attitude_map.h"
#include "cbf_teleop/core/param_range.h"

namespace cbf_teleop {
namespace {

/// Below this height above the ground it armed at [m], and slower than kOnGroundSpeed_mps, the
/// vehicle may stand on it: the ground's reaction would enter the thrust scale (the observer
/// does not learn there), the touchdown floor has nothing to brake, and tilt winds up the attitude
/// loop. Once standing it stands until it leaves the band: mocap noise on the estimate's speed
/// must not let a tilt through now and then (each one winds the attitude loop up further, and the
/// vehicle lifts off leaning).
constexpr double kOnGroundBand_m = 0.03;
constexpr double kOnGroundSpeed_mps = 0.1;
/// A vehicle counted as standing that moves faster than this [m/s] skims over the ground: it is
/// flying again (the walls need its tilt).
constexpr double kSkimmingSpeed_mps = 0.25;
/// The touchdown floor is left out only this close to the ground [m]: a fall from higher, with
/// the thrust cut, would meet it faster than a touchdown may.
constexpr double kStandingBand_m = 0.01;
/// The floors' braking budget never falls below this share of g, however weak the thrust scale
/// says the vehicle is (a vehicle that cannot brake at all is beyond any budget).
constexpr double kMinUpBudgetShare = 0.02;

}  // namespace

std::vector<std::string> RobustBrakingParams::validate() const {
  std::vector<std::string> e;
  checkRange("vehicle.attitude_dead_time_s", attitude_dead_time_s, closedRange(0.0, 0.1), &e);
  checkRange("vehicle.yaw_rate_time_constant_s", yaw_rate_time_constant_s, closedRange(0.0, 0.3),
             &e);
  const std::string p = "rectifier.robust_braking.";
  checkRange(p + "time_constant_uncertainty", time_constant_uncertainty, closedRange(0.0, 1.0), &e);
  checkRange(p + "latency_uncertainty_s", latency_uncertainty_s, closedRange(0.0, 0.05), &e);
  checkRange(p + "horizontal_margin_mps2", horizontal_margin_mps2, closedRange(0.0, 5.0), &e);
  checkRange(p + "vertical_margin_mps2", vertical_margin_mps2, closedRange(0.0, 5.0), &e);
  checkRange(p + "margin_band_m", margin_band_m, openClosedRange(0.0, 5.0), &e);
  checkRange(p + "max_yaw_rate_near_walls_dps", max_yaw_rate_near_walls_radps,
             openClosedRange(0.0, 2.0 * kPi).shownIn(kRadToDeg, ""), &e);
  checkRange(p + "yaw_cap_distance_m", yaw_cap_distance_m, closedRange(0.0, 5.0), &e);
  checkRange(p + "thrust_scale_time_constant_s", thrust_scale_time_constant_s,
             closedRange(0.05, 10.0), &e);
  checkRange(p + "thrust_scale_range", thrust_scale_range, openRange(0.0, 1.0), &e);
  checkRange(p + "touchdown_speed_mps", touchdown_speed_mps, openClosedRange(0.0, 1.0), &e);
  return e;
}

RobustBrakingModel::RobustBrakingModel(const BrakingModelParams& braking,
                                       const RobustBrakingParams& robust,
                                       const ConfiguredVehicle& vehicle,
                                       std::vector<NamedBarrier>* barriers)
    : braking_(braking),
      robust_(robust),
      vehicle_(vehicle),
      barriers_(barriers),
      observer_(VehicleObserverParams{braking.observer, robust.thrust_scale_time_constant_s,
                                      robust.thrust_scale_range}) {
  const double m = vehicle.mass_kg;
  AccelerationLimits limits;
  limits.horizontal_mps2 = kGravity_mps2 * std::tan(vehicle.max_tilt_rad);
  limits.up_mps2 = vehicle.thrust_max_n * std::cos(vehicle.max_tilt_rad) / m - kGravity_mps2;
  limits.down_mps2 = kGravity_mps2 - vehicle.thrust_min_n / m;
  up_budget_mps2_ = braking.vertical_budget_fraction * limits.up_mps2;
  if (static_cast<int>(barriers->size()) < kMaxBarriers) {
    NamedBarrier touchdown;
    touchdown.name = "touchdown";
    touchdown.barrier = Barrier::halfSpace(Eigen::Vector3d::UnitZ(), 0.0);
    touchdown.vertical = true;
    barriers->push_back(touchdown);
    touchdown_index_ = static_cast<int>(barriers->size()) - 1;
  }
  // Gains for every barrier (touchdown a floor like the others), then the speed limits.
  setUpBrakingBarriers(braking_, limits, barriers, &gains_);
  for (std::size_t i = 0; i < barriers->size(); ++i) {
    const NamedBarrier& b = (*barriers)[i];
    floor_[i] = b.vertical && b.barrier.normal.z() > 0.0;
  }
  touchdown_ = Barrier::halfSpace(Eigen::Vector3d::UnitZ(), 0.0);

  timing_.radio_latency_s = braking.radio_latency_s;
  timing_.attitude_dead_time_s = robust.attitude_dead_time_s;
  timing_.attitude_time_constant_s = braking.attitude_time_constant_s;
  timing_.motor_time_constant_s = braking.motor_time_constant_s;
  timing_.yaw_rate_time_constant_s = robust.yaw_rate_time_constant_s;
  const double slower = 1.0 + robust.time_constant_uncertainty;
  worst_ = timing_;
  worst_.attitude_dead_time_s += robust.latency_uncertainty_s;
  worst_.attitude_time_constant_s *= slower;
  worst_.motor_time_constant_s *= slower;
  worst_.yaw_rate_time_constant_s *= slower;
  // The rows are judged where the commands in flight have taken the vehicle: after the radio
  // latency and the dead time; the lags after it are in the rows (brakingLagRow()).
  horizon_xy_s_ = worst_.radio_latency_s + worst_.attitude_dead_time_s;
  horizon_z_s_ = worst_.radio_latency_s + robust.latency_uncertainty_s;
  prediction_.horizon_xy_s = horizon_xy_s_;
  prediction_.horizon_z_s = horizon_z_s_;
}

void RobustBrakingModel::reset() {
  lag_.reset();
  observer_.reset();
  has_ground_ = false;
  on_ground_ = false;
  standing_ = false;
}

BrakingGains RobustBrakingModel::gainsNow(int index) const {
  if (!floor_[index]) return gains_[index];
  BrakingGains g = gains_[index];
  g.braking_mps2 = up_budget_mps2_;
  return g;
}

const BarrierPrediction& RobustBrakingModel::predict(double t_s, const VehicleState& state,
                                                     double yaw_rate_radps) {
  if (!has_ground_) {
    has_ground_ = true;
    ground_z_m_ = state.position_m.z();
  }
  // The specific thrust the configured vehicle has at the measured attitude and the thrust the
  // commands sent make now; what the estimate shows beyond it is learned, except on the ground
  // (its reaction) and while coasting (the state is the model's own).
  const double thrust_n = lag_.thrustAt(t_s, timing_);
  const Eigen::Matrix3d rotation = rotationZxy(state.roll_rad, state.pitch_rad, state.yaw_rad);
  const Eigen::Vector3d f = rotation.col(2) * (thrust_n / vehicle_.mass_kg);
  const bool near_ground = state.position_m.z() < ground_z_m_ + kOnGroundBand_m;
  const double speed = state.velocity_mps.norm();
  on_ground_ =
      near_ground && (on_ground_ ? speed < kSkimmingSpeed_mps : speed < kOnGroundSpeed_mps);
  standing_ = on_ground_ && state.position_m.z() < ground_z_m_ + kStandingBand_m &&
              state.velocity_mps.z() > -kOnGroundSpeed_mps;
  const bool on_ground = on_ground_;
  // Near the ground a touchdown's stop, or the ground holding the vehicle, is no thrust.
  if (state.coasting || near_ground) {
    observer_.restart();
  } else {
    observer_.update(t_s, state.velocity_mps, state.yaw_rad, f);
  }
  BarrierPrediction& p = prediction_;
  // Standing on the ground the vehicle is held level by it while the attitude loop integrates a
  // tilt it cannot reach, and lifts off with that wound up: send it level until it is off.
  p.max_tilt_rad = on_ground ? 0.0 : std::numeric_limits<double>::infinity();
  p.thrust_scale = observer_.thrustScale();
  const double unlearned =
      robust_.thrust_scale_range *
      std::exp(-observer_.thrustScaleLearnedS() / robust_.thrust_scale_time_constant_s);
  p.thrust_scale_low = p.thrust_scale * (1.0 - unlearned);
  p.disturbance_mps2 = observer_.bias(state.yaw_rad);
  // The floors brake at what the thrust the vehicle is sure to have gives at the tilt limit.
  const double up = p.thrust_scale_low * vehicle_.thrust_max_n * std::cos(vehicle_.max_tilt_rad) /
                        vehicle_.mass_kg -
                    kGravity_mps2;
  up_budget_mps2_ =
      std::max(kMinUpBudgetShare * kGravity_mps2, braking_.vertical_budget_fraction * up);

  // The yaw rate, capped while a horizontal barrier is near: within yaw_cap_distance_m of where
  // its braking curve starts for the speed the vehicle approaches it at.
  bool near = false;
  for (std::size_t i = 0; i < barriers_->size() && !near; ++i) {
    const NamedBarrier& b = (*barriers_)[i];
    if (b.vertical || b.barrier.shape == BarrierShape::kHorizontalSpeed) continue;
    const BarrierValue value = evaluateBarrier(b.barrier, state.position_m);
    const double approach = std::max(0.0, -value.gradient.dot(state.velocity_mps));
    near = value.h < brakingHeight(gains_[i], approach) + robust_.yaw_cap_distance_m;
  }
  const double cap = robust_.max_yaw_rate_near_walls_radps;
  p.yaw_rate_capped = near && std::fabs(yaw_rate_radps) > cap;
  p.yaw_rate_radps = p.yaw_rate_capped ? std::copysign(cap, yaw_rate_radps) : yaw_rate_radps;

  LagStart start;
  start.t_s = t_s;
  start.position_m = state.position_m;
  start.velocity_mps = state.velocity_mps;
  const double c = std::cos(state.yaw_rad), s = std::sin(state.yaw_rad);
  const Eigen::Vector2d f_xy = p.thrust_scale * f.head<2>();
  start.horizontal_mps2 =
      Eigen::Vector2d(c * f_xy.x() + s * f_xy.y(), -s * f_xy.x() + c * f_xy.y());
  start.yaw_rad = state.yaw_rad;
  start.attitude_age_s = state.attitude_age_s;
  start.vertical_mps2 = p.thrust_scale * f.z() - kGravity_mps2;
  start.bias_mps2 = p.disturbance_mps2;
  start.yaw_rate_radps = p.yaw_rate_radps;
  // The command decided now is realised over the attitude lag after the dead time: map it with
  // the heading then (the identified lag: a slower one is not a safer heading).
  const LagPrediction predicted =
      lag_.predict(start, worst_, horizon_xy_s_, horizon_z_s_, timing_.attitude_time_constant_s);
  p.position_m = predicted.position_m;
  p.velocity_mps = predicted.velocity_mps;
  acceleration_mps2_ = predicted.acceleration_mps2;
  p.yaw_rad = predicted.yaw_rad;
  // The bias the command will meet: its trim part turned to the heading it is realised at.
  p.disturbance_mps2 = observer_.bias(p.yaw_rad);

  // The touchdown floor: at the ground the braking curve allows touchdown_speed_mps, i.e. the
  // curve of a floor h_td below it, v_max(h_td) = v_td.
  const double h_td = brakingHeight(gainsNow(touchdown_index_ >= 0 ? touchdown_index_ : 0),
                                    robust_.touchdown_speed_mps);
  touchdown_ = Barrier::halfSpace(Eigen::Vector3d::UnitZ(), ground_z_m_ - h_td);
  return p;
}

EcbfRow RobustBrakingModel::row(const BarrierValue& value, int index) const {
  const bool vertical = (*barriers_)[index].vertical;
  const double lag_s = vertical ? worst_.motor_time_constant_s : worst_.attitude_time_constant_s;
  EcbfRow r =
      brakingLagRow(value, prediction_.velocity_mps, acceleration_mps2_, gainsNow(index), lag_s);
  const double margin = vertical ? robust_.vertical_margin_mps2 : robust_.horizontal_margin_mps2;
  const double band = robust_.margin_band_m;
  const double share = std::clamp(2.0 - value.h / band, 0.0, 1.0);
  // ψ̇ + α·ψ ≥ μ·σ(h)·‖∇h‖ with the vehicle's acceleration û + d̂: an error up to μ along the
  // normal keeps ψ ≥ 0 where σ = 1.
  r.b -= margin * share * r.a.norm() + r.a.dot(prediction_.disturbance_mps2);
  return r;
}

BarrierRows RobustBrakingModel::rows(int index, const NamedBarrier& barrier,
                                     const VehicleState& state, double margin_m) const {
  BarrierRows out;
  out.count = 1;
  if (barrier.barrier.shape == BarrierShape::kHorizontalSpeed) {
    out.row[0] = speedLimitLagRow(barrier.barrier, prediction_.velocity_mps, acceleration_mps2_,
                                  worst_.attitude_time_constant_s);
    out.row[0].b -= out.row[0].a.dot(prediction_.disturbance_mps2);
    return out;
  }
  const bool touchdown = index == touchdown_index_;
  const Barrier& b = touchdown ? touchdown_ : barrier.barrier;
  out.row[0] = row(evaluateBarrier(b, prediction_.position_m, margin_m), index);
  if (touchdown && standing_) {
    // Standing on the ground the touchdown floor has nothing to brake (and would ask for thrust
    // against the ground's reaction): it holds from lift-off, and whenever the vehicle sinks.
    out.count = 0;
  }
  return out;
}

void RobustBrakingModel::commandSent(double t_s, const Eigen::Vector3d& u_hat_mps2,
                                     const CrazyflieCommand& command) {
  // In the frame of the heading it was mapped with: what the attitude loop is asked to tilt to.
  const double c = std::cos(prediction_.yaw_rad), s = std::sin(prediction_.yaw_rad);
  const Eigen::Vector2d b(c * u_hat_mps2.x() + s * u_hat_mps2.y(),
                          -s * u_hat_mps2.x() + c * u_hat_mps2.y());
  lag_.push(t_s, b, u_hat_mps2.z(), pwmToThrust(vehicle_.thrust_map, command.thrust_pwm),
            command.yaw_rate_radps);
}

}  // namespace cbf_teleop
