// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
#include "cbf_teleop/core/rectifier.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <utility>

namespace cbf_teleop {
namespace {

constexpr double kMaxTiltLimit_rad = 60.0 * M_PI / 180.0;

/// How far a curved wall's normal may turn while a command is in flight (speed·D/R) [rad]. The
/// delay model (CommandHistory) is exact for straight motion; along a curved wall the attitude
/// loop's real response (not a pure delay) turns the delivered acceleration away from the one
/// needed. Measured in the tube (R 0.8 m, D 0.15 s, rammer, 3 seeds): a speed limit of 0.5 m/s
/// left it by 5.9 mm, 0.7 by 10, 0.9 by 20, 1.1 by 25; 0.1 rad gives 0.53 m/s.
constexpr double kMaxWallTurnOverDelay_rad = 0.1;

bool finite(const CrazyflieCommand& c) {
  return std::isfinite(c.roll_rad) && std::isfinite(c.pitch_rad) &&
         std::isfinite(c.yaw_rate_radps) && std::isfinite(c.thrust_pwm);
}

bool finite(const VehicleState& s) {
  return s.position_m.allFinite() && s.velocity_mps.allFinite() && std::isfinite(s.yaw_rad) &&
         std::isfinite(s.tilt_rad);
}

}  // namespace

std::vector<std::string> RectifierParams::validate() const {
  std::vector<std::string> errors = thrust_map.validate();
  for (std::string& e : errors) e = "vehicle.thrust_map." + e;
  const AccelerationMap& m = acceleration_map;
  if (!(std::isfinite(m.mass_kg) && m.mass_kg > 0.0)) {
    errors.push_back("vehicle.mass_kg: must be finite and > 0");
  }
  if (!(std::isfinite(m.max_compensated_tilt_rad) && m.max_compensated_tilt_rad > 0.0 &&
        m.max_compensated_tilt_rad < M_PI / 2)) {
    errors.push_back("rectifier.max_compensated_tilt_deg: must be in (0, 90)");
  }
  if (!(std::isfinite(max_tilt_rad) && max_tilt_rad > 0.0 && max_tilt_rad <= kMaxTiltLimit_rad)) {
    errors.push_back("vehicle.max_tilt_deg: must be in (0, 60]");
  }
  if (!(qp_weight.allFinite() && (qp_weight.array() > 0.0).all())) {
    errors.push_back("rectifier.qp_weight: every entry must be finite and > 0");
  } else if (!((qp_weight.array() >= 1.0 / kMaxQpWeightRatio).all() &&
               (qp_weight.array() <= kMaxQpWeightRatio).all() &&
               qp_weight.maxCoeff() <= kMaxQpWeightRatio * qp_weight.minCoeff())) {
    // W is the QP's Hessian: its condition number is max/min, and [1e300, 1e-300, 1] leaves
    // the solver's tolerances meaningless (an invalid QP at the first armed step).
    errors.push_back(
        "rectifier.qp_weight: every entry must be in [1e-3, 1e3] and max/min <= 1e3 "
        "(the condition number of the QP's Hessian)");
  }
  if (!(std::isfinite(attitude_lag_compensation_s) && attitude_lag_compensation_s >= 0.0 &&
        attitude_lag_compensation_s <= 0.5)) {
    errors.push_back("rectifier.attitude_lag_compensation_s: must be in [0, 0.5]");
  }
  if (barrier_model == BarrierModel::kBraking) {
    const BrakingModelParams& b = braking;
    const auto in = [](double x, double lo, double hi) {
      return std::isfinite(x) && x >= lo && x <= hi;
    };
    if (!in(b.attitude_time_constant_s, 0.01, 0.3)) {
      errors.push_back("vehicle.attitude_time_constant_s: must be in [0.01, 0.3]");
    }
    if (!in(b.motor_time_constant_s, 0.0, 0.2)) {
      errors.push_back("vehicle.motor_time_constant_s: must be in [0, 0.2]");
    }
    if (!in(b.radio_latency_s, 0.0, 0.1)) {
      errors.push_back("rectifier.radio_latency_s: must be in [0, 0.1]");
    }
    for (const auto& [value, name] : {std::pair<double, const char*>{b.horizontal_budget_fraction,
                                                                     "horizontal_budget_fraction"},
                                      {b.vertical_budget_fraction, "vertical_budget_fraction"}}) {
      if (!(in(value, 0.0, 1.0) && value > 0.0 && value < 1.0)) {
        errors.push_back(std::string("rectifier.braking.") + name + ": must be in (0, 1)");
      }
    }
    const double gains[4] = {b.horizontal_wall_gain_per_s, b.horizontal_rate_per_s,
                             b.vertical_wall_gain_per_s, b.vertical_rate_per_s};
    const char* names[4] = {"horizontal_wall_gain_per_s", "horizontal_rate_per_s",
                            "vertical_wall_gain_per_s", "vertical_rate_per_s"};
    for (int i = 0; i < 4; ++i) {
      if (!(in(gains[i], 0.0, 100.0) && gains[i] > 0.0)) {
        errors.push_back(std::string("rectifier.braking.") + names[i] + ": must be in (0, 100]");
      }
    }
  }
  if (barrier_model == BarrierModel::kBraking) {
    const double t = braking.disturbance_time_constant_s;
    if (!(std::isfinite(t) && (t == 0.0 || (t >= 0.05 && t <= 10.0)))) {
      errors.push_back("rectifier.braking.disturbance_time_constant_s: must be 0 or in [0.05, 10]");
    }
    const double d = braking.max_disturbance_mps2;
    if (!(std::isfinite(d) && d >= 0.0 && d <= 5.0)) {
      errors.push_back("rectifier.braking.max_disturbance_mps2: must be in [0, 5]");
    }
  }
  if (qp.max_iterations < 4) errors.push_back("rectifier.qp.max_iterations: must be >= 4");
  if (!(std::isfinite(qp.feasibility_tolerance) && qp.feasibility_tolerance >= 0.0 &&
        qp.feasibility_tolerance < 1e-3)) {
    errors.push_back("rectifier.qp.feasibility_tolerance: must be in [0, 1e-3)");
  }
  if (!(std::isfinite(qp.relaxation_tolerance) && qp.relaxation_tolerance > 0.0 &&
        qp.relaxation_tolerance < 1e-2)) {
    errors.push_back("rectifier.qp.relaxation_tolerance: must be in (0, 1e-2)");
  }
  if (errors.empty()) {
    // The vehicle must be able to hover at the largest tilt with the thrust it has.
    const double f_max = pwmToThrust(thrust_map, thrust_map.pwm_max);
    const double weight = m.mass_kg * kGravity_mps2;
    if (f_max * std::cos(max_tilt_rad) * std::cos(max_tilt_rad) <= weight) {
      errors.push_back(
          "vehicle.thrust_map.pwm_max: the thrust at pwm_max cannot hold the vehicle's weight at "
          "max_tilt_deg (reduce the mass, the tilt limit or raise pwm_max)");
    }
    if (pwmToThrust(thrust_map, thrust_map.pwm_min) >= weight) {
      errors.push_back(
          "vehicle.thrust_map.pwm_min: the thrust at pwm_min already lifts the vehicle");
    }
  }
  return errors;
}

Rectifier::Rectifier(const RectifierParams& params, std::vector<NamedBarrier> barriers)
    : params_(params), barriers_(std::move(barriers)) {
  thrust_min_n_ = pwmToThrust(params_.thrust_map, params_.thrust_map.pwm_min);
  thrust_max_n_ = pwmToThrust(params_.thrust_map, params_.thrust_map.pwm_max);
  hover_pwm_ = thrustToPwm(params_.thrust_map, params_.acceleration_map.mass_kg * kGravity_mps2);
  if (params_.barrier_model == BarrierModel::kBraking) setUpBraking();
  reset();
}

void Rectifier::setUpBraking() {
  const BrakingModelParams& p = params_.braking;
  const double m = params_.acceleration_map.mass_kg;
  const double horizontal = kGravity_mps2 * std::tan(params_.max_tilt_rad);
  const double up = thrust_max_n_ * std::cos(params_.max_tilt_rad) / m - kGravity_mps2;
  const double down = kGravity_mps2 - thrust_min_n_ / m;
  const BrakingGains horizontal_gains{p.horizontal_budget_fraction * horizontal,
                                      p.horizontal_wall_gain_per_s, p.horizontal_rate_per_s};
  const int given = static_cast<int>(barriers_.size());
  for (int i = 0; i < given; ++i) {
    const NamedBarrier& nb = barriers_[i];
    if (nb.vertical) {
      const bool floor = nb.barrier.normal.z() > 0.0;
      braking_[i] = BrakingGains{p.vertical_budget_fraction * (floor ? up : down),
                                 p.vertical_wall_gain_per_s, p.vertical_rate_per_s};
    } else {
      braking_[i] = horizontal_gains;
    }
  }
  // A keep-in cylinder's wall curves round the vehicle: flying along it takes v²/R of the budget
  // (the row's vᵀ∇²h·v), which the braking curve does not bound. Limit the speed so that braking
  // at a_b and turning with the wall together stay within g·tan(max tilt), and so that the wall
  // turns little while a command is in flight (kMaxWallTurnOverDelay_rad).
  for (int i = 0; i < given && static_cast<int>(barriers_.size()) < kMaxBarriers; ++i) {
    const Barrier& b = barriers_[i].barrier;
    if (b.shape != BarrierShape::kVerticalCylinder || b.keep_out) continue;
    const double v_max =
        std::min(curvedWallSpeedLimit(horizontal, horizontal_gains.braking_mps2, b.radius_m),
                 kMaxWallTurnOverDelay_rad * b.radius_m / p.horizontalDelayS());
    NamedBarrier limit;
    limit.name = barriers_[i].name + "/speed_limit";
    limit.barrier = Barrier::horizontalSpeedLimit(v_max, p.horizontal_rate_per_s);
    barriers_.push_back(limit);
  }
}

void Rectifier::updateDisturbance(const Eigen::Vector3d& velocity_mps, double t_s) {
  const BrakingModelParams& p = params_.braking;
  if (p.disturbance_time_constant_s <= 0.0) return;
  if (observer_started_ && t_s > observer_t_s_) {
    const double dt = t_s - observer_t_s_;
    // What the estimate says the vehicle did, minus what the delayed commands made it do.
    const Eigen::Vector3d measured = (velocity_mps - observer_velocity_mps_) / dt;
    const Eigen::Vector3d commanded =
        history_.actingAt(t_s, p.horizontalDelayS(), p.verticalDelayS());
    const double gain = std::min(1.0, dt / p.disturbance_time_constant_s);
    disturbance_mps2_ += gain * (measured - commanded - disturbance_mps2_);
    const double d_max = p.max_disturbance_mps2;
    disturbance_mps2_ = disturbance_mps2_.cwiseMax(-d_max).cwiseMin(d_max);
  }
  observer_velocity_mps_ = velocity_mps;
  observer_t_s_ = t_s;
  observer_started_ = true;
}

void Rectifier::reset() {
  history_.reset();
  disturbance_mps2_.setZero();
  observer_started_ = false;
  engaged_.fill(false);
  last_u_hat_mps2_.setZero();
  lagged_accel_xy_mps2_.setZero();
  has_last_step_ = false;
  has_warm_ = false;
}

void Rectifier::addInputLimitRows(double yaw_rad, double tilt_measured_rad,
                                  QpProblem* problem) const {
  const AccelerationMap& map = params_.acceleration_map;
  const double c = std::cos(yaw_rad);
  const double s = std::sin(yaw_rad);
  const Eigen::Vector3d forward(c, s, 0.0);  // a_x' = forward·a
  const Eigen::Vector3d left(-s, c, 0.0);    // a_y' = left·a
  const double tan_max = std::tan(params_.max_tilt_rad);
  const double m = map.mass_kg;

  if (map.model == AttitudeModel::kSmallAngle) {
    // eq. (6): |a_x'| = g|θ| ≤ g·θ_max, |a_y'| = g|φ| ≤ g·θ_max.
    const double limit = kGravity_mps2 * params_.max_tilt_rad;
    problem->addRow(forward, limit);
    problem->addRow(-forward, limit);
    problem->addRow(left, limit);
    problem->addRow(-left, limit);
  } else {
    // t ∥ R·e₃: |t_y'| = t_z·tan φ and |t_x'| = t_z·tan θ / cos φ, with t_z = a_z + g.
    // Rows a·(±dir) − T·a_z ≤ T·g contain every |φ|, |θ| ≤ θ_max (see RectifierParams).
    const double t_roll = tan_max;
    const double t_pitch = tan_max / std::cos(params_.max_tilt_rad);
    const Eigen::Vector3d ez = Eigen::Vector3d::UnitZ();
    problem->addRow(forward - t_pitch * ez, t_pitch * kGravity_mps2);
    problem->addRow(-forward - t_pitch * ez, t_pitch * kGravity_mps2);
    problem->addRow(left - t_roll * ez, t_roll * kGravity_mps2);
    problem->addRow(-left - t_roll * ez, t_roll * kGravity_mps2);
  }

  // Thrust range: t_z = κ·F/m with F in [F_min, F_max]. With the measured tilt or the
  // small-angle model κ is known exactly; for the exact model it depends on the command's own
  // angles, κ ∈ [cos²θ_max, 1], and the rows take the bounds that contain every command.
  double kappa_high = 1.0;
  double kappa_low = 1.0;
  if (map.thrust_from_measured_tilt) {
    kappa_high = kappa_low = map.verticalThrustShare(0.0, 0.0, tilt_measured_rad);
  } else if (map.model == AttitudeModel::kExact) {
    kappa_low = std::cos(params_.max_tilt_rad) * std::cos(params_.max_tilt_rad);
  }
  problem->addRow(Eigen::Vector3d::UnitZ(), kappa_high * thrust_max_n_ / m - kGravity_mps2);
  problem->addRow(-Eigen::Vector3d::UnitZ(), kGravity_mps2 - kappa_low * thrust_min_n_ / m);
}

void Rectifier::step(const CrazyflieCommand& pilot, const VehicleState& state, double t_s,
                     RectifierResult* out) {
  (void)t_s;
  RectifierResult& r = *out;
  const AccelerationMap& map = params_.acceleration_map;
  r.num_barriers = static_cast<int>(barriers_.size());
  r.input_valid = finite(pilot) && finite(state);
  if (!r.input_valid) {
    r.command = CrazyflieCommand{0.0, 0.0, 0.0, hover_pwm_};
    r.pilot = AttitudeThrust{};
    r.rectified = AttitudeThrust{0.0, 0.0, pwmToThrust(params_.thrust_map, hover_pwm_)};
    r.u_mps2.setZero();
    r.u_hat_mps2.setZero();
    r.qp = QpSolution{};
    r.num_qp_rows = 0;
    for (int i = 0; i < r.num_barriers; ++i) r.barriers[i] = BarrierStatus{};
    r.overridden = true;
    r.tilt_clamped = false;
    has_warm_ = false;
    if (params_.barrier_model == BarrierModel::kBraking) history_.push(t_s, r.u_hat_mps2);
    return;
  }

  r.pilot = AttitudeThrust{pilot.roll_rad, pilot.pitch_rad,
                           pwmToThrust(params_.thrust_map, pilot.thrust_pwm)};
  r.u_mps2 = map.toAcceleration(r.pilot, state.yaw_rad, state.tilt_rad);

  QpProblem problem;
  problem.target = r.u_mps2;
  problem.weight = params_.qp_weight;
  addInputLimitRows(state.yaw_rad, state.tilt_rad, &problem);

  // The attitude loop realises a new horizontal û only after a lag τ (thrust, and so the
  // vertical, follows within the motor lag). Judge the barriers where the vehicle will be by
  // then: carried by the horizontal acceleration it is actually producing, modelled as û passed
  // through a first-order lag of τ. (Predicting with the raw last û instead closes an algebraic
  // loop through the rows that is unstable for fast poles.)
  const bool braking = params_.barrier_model == BarrierModel::kBraking;
  Eigen::Vector3d position = state.position_m;
  Eigen::Vector3d velocity = state.velocity_mps;
  if (braking) {
    // Predictor feedback: where the commands already sent take the vehicle once they have all
    // arrived; the command of this step acts there without delay (CommandHistory).
    const BrakingModelParams& bp = params_.braking;
    r.prediction_horizon_xy_s = bp.horizontalDelayS();
    r.prediction_horizon_z_s = bp.verticalDelayS();
    // A coasting state is the model's own prediction: nothing to learn from, and the velocity
    // it ends on must not be differenced with one from before the gap.
    if (state.coasting) {
      observer_started_ = false;
    } else {
      updateDisturbance(state.velocity_mps, t_s);
    }
    history_.predict(t_s, r.prediction_horizon_xy_s, r.prediction_horizon_z_s, state.position_m,
                     state.velocity_mps, &position, &velocity);
    // The bias acts over the whole horizon on top of the commands.
    const Eigen::Vector3d d = disturbance_mps2_;
    const Eigen::Vector3d horizon(r.prediction_horizon_xy_s, r.prediction_horizon_xy_s,
                                  r.prediction_horizon_z_s);
    position += 0.5 * d.cwiseProduct(horizon).cwiseProduct(horizon);
    velocity += d.cwiseProduct(horizon);
  } else {
    const double lag = params_.attitude_lag_compensation_s;
    if (lag > 0.0 && has_last_step_ && t_s > last_step_s_) {
      const double alpha = std::min(1.0, (t_s - last_step_s_) / lag);
      lagged_accel_xy_mps2_ += alpha * (last_u_hat_mps2_.head<2>() - lagged_accel_xy_mps2_);
    }
    has_last_step_ = true;
    last_step_s_ = t_s;
    position += state.velocity_mps * lag;
    position.head<2>() += 0.5 * lagged_accel_xy_mps2_ * lag * lag;
    velocity.head<2>() += lagged_accel_xy_mps2_ * lag;
    position.z() = state.position_m.z();
    r.prediction_horizon_xy_s = lag;
    r.prediction_horizon_z_s = lag;
  }
  r.predicted_position_m = position;
  r.predicted_velocity_mps = velocity;
  r.disturbance_mps2 = braking ? disturbance_mps2_ : Eigen::Vector3d::Zero();
  bool layout_changed = false;
  // An uncertain position (VehicleState::barrier_margin_m) moves every position barrier's zero
  // set inwards by that much.
  const double margin_m = std::max(0.0, state.barrier_margin_m);
  const auto judged = [margin_m](const Barrier& barrier, const Eigen::Vector3d& at) {
    BarrierValue value = evaluateBarrier(barrier, at);
    value.h -= margin_m;
    return value;
  };
  for (int i = 0; i < r.num_barriers; ++i) {
    const NamedBarrier& nb = barriers_[i];
    EcbfRow row;
    if (nb.barrier.shape == BarrierShape::kHorizontalSpeed) {
      row = speedLimitRow(nb.barrier, velocity);
    } else if (braking) {
      row = brakingRow(judged(nb.barrier, position), velocity, braking_[i]);
    } else {
      row = ecbfRow(judged(nb.barrier, position), velocity, nb.gains);
    }
    BarrierStatus& status = r.barriers[i];
    status = BarrierStatus{};
    status.h_m = row.h;
    status.h_dot_mps = row.h_dot;
    // Engaged once the vehicle is inside, margin or not: a margin that grows while coasting
    // must not keep an unengaged barrier unengaged.
    const bool position_barrier = nb.barrier.shape != BarrierShape::kHorizontalSpeed;
    if (!engaged_[i] && row.h + (position_barrier ? margin_m : 0.0) >= 0.0) {
      engaged_[i] = true;
      layout_changed = true;
    }
    status.engaged = engaged_[i];
    // A row with no gradient (the speed limit at rest, a super-ellipsoid's centre) cannot be
    // changed by û: leaving it out is exact when b ≥ 0 and the only choice when b < 0.
    if (engaged_[i] && row.a.squaredNorm() > 1e-24) {
      row_to_barrier_[problem.num_rows] = i;
      // The vehicle's acceleration is û + d̂: a·(û + d̂) ≤ b.
      problem.addRow(row.a, row.b - row.a.dot(r.disturbance_mps2));
      // The predictor makes the state D ahead safe; where the delay model is not exact (the
      // attitude loop is no pure delay) the path to it can dip across a curved zero set (a
      // vehicle sliding along the obstacle at 0.9 m/s was 2.4 cm inside it with the predicted
      // state on its surface). The same barrier at the state now bounds that (2.1 mm).
      if (braking && nb.barrier.shape != BarrierShape::kHorizontalSpeed &&
          problem.num_rows < kQpMaxRows) {
        const EcbfRow now =
            brakingRow(judged(nb.barrier, state.position_m), state.velocity_mps, braking_[i]);
        row_to_barrier_[problem.num_rows] = i;
        problem.addRow(now.a, now.b - now.a.dot(r.disturbance_mps2));
      }
    }
  }
  r.num_qp_rows = problem.num_rows;
  if (layout_changed) has_warm_ = false;

  r.qp = solveQpRelaxed(problem, kInputLimitRows, params_.qp, has_warm_ ? &warm_ : nullptr);
  warm_ = r.qp.active;
  has_warm_ = r.qp.status == QpStatus::kOptimal || r.qp.status == QpStatus::kRelaxed;
  for (int k = 0; k < r.qp.active.size; ++k) {
    const int row = r.qp.active.rows[k];
    if (row >= kInputLimitRows) {
      BarrierStatus& status = r.barriers[row_to_barrier_[row]];
      status.active = true;
      status.multiplier = r.qp.active.multipliers[k];
    }
  }

  if (r.qp.active.size == 0 && r.qp.status == QpStatus::kOptimal) {
    // Nothing binds: the pilot's own command, bit for bit.
    r.u_hat_mps2 = r.u_mps2;
    last_u_hat_mps2_ = r.u_hat_mps2;
    r.rectified = r.pilot;
    r.command = pilot;
    r.command.thrust_pwm =
        std::clamp(pilot.thrust_pwm, params_.thrust_map.pwm_min, params_.thrust_map.pwm_max);
    r.overridden = r.command.thrust_pwm != pilot.thrust_pwm;
    r.tilt_clamped = false;
    if (braking) history_.push(t_s, r.u_hat_mps2);
    return;
  }
  r.u_hat_mps2 = r.qp.x;
  r.thrust_saturated = false;
  if (map.model == AttitudeModel::kExact && !map.thrust_from_measured_tilt) {
    // The linear thrust row bounds only t_z, but here F = m‖t‖. Where that exceeds F_max the
    // motors saturate: keep the direction (the angles) and report the t they deliver.
    const double t_max = thrust_max_n_ / map.mass_kg;
    const Eigen::Vector3d t = r.u_hat_mps2 + kGravity_mps2 * Eigen::Vector3d::UnitZ();
    if (t.norm() > t_max) {
      r.u_hat_mps2 = t * (t_max / t.norm()) - kGravity_mps2 * Eigen::Vector3d::UnitZ();
      r.thrust_saturated = true;
    }
  }
  r.rectified = map.toAttitude(r.u_hat_mps2, state.yaw_rad, state.tilt_rad);
  // The exact model's pitch rows admit up to atan(tan θ_max / cos θ_max) (see RectifierParams):
  // never send more than θ_max; û is then what the clamped angles give.
  const double max_tilt = params_.max_tilt_rad;
  r.tilt_clamped =
      std::fabs(r.rectified.roll_rad) > max_tilt || std::fabs(r.rectified.pitch_rad) > max_tilt;
  if (r.tilt_clamped) {
    r.rectified.roll_rad = std::clamp(r.rectified.roll_rad, -max_tilt, max_tilt);
    r.rectified.pitch_rad = std::clamp(r.rectified.pitch_rad, -max_tilt, max_tilt);
    if (map.model == AttitudeModel::kExact && !map.thrust_from_measured_tilt) {
      // Here t_z = F·cos φ·cos θ / m: keep the QP's vertical acceleration at the clamped angles
      // (the same F would climb; in the tube it overshot the ceiling by 1.5 mm).
      const double share = std::cos(r.rectified.roll_rad) * std::cos(r.rectified.pitch_rad);
      r.rectified.thrust_n =
          std::min(thrust_max_n_, map.mass_kg * (r.u_hat_mps2.z() + kGravity_mps2) / share);
    }
    r.u_hat_mps2 = map.toAcceleration(r.rectified, state.yaw_rad, state.tilt_rad);
  }
  last_u_hat_mps2_ = r.u_hat_mps2;
  if (braking) history_.push(t_s, r.u_hat_mps2);
  r.command.roll_rad = r.rectified.roll_rad;
  r.command.pitch_rad = r.rectified.pitch_rad;
  r.command.yaw_rate_radps = pilot.yaw_rate_radps;
  r.command.thrust_pwm = thrustToPwm(params_.thrust_map, r.rectified.thrust_n);
  r.rectified.thrust_n = pwmToThrust(params_.thrust_map, r.command.thrust_pwm);
  r.overridden = r.command.roll_rad != pilot.roll_rad || r.command.pitch_rad != pilot.pitch_rad ||
                 r.command.thrust_pwm != pilot.thrust_pwm;
}

}  // namespace cbf_teleop
