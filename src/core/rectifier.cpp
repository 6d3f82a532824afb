// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
#include "cbf_teleop/core/rectifier.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <utility>

#include "cbf_teleop/core/angles.h"
#include "cbf_teleop/core/barrier_model/paper_ecbf.h"
#include "cbf_teleop/core/barrier_model/robust_braking.h"
#include "cbf_teleop/core/enum_names.h"
#include "cbf_teleop/core/param_range.h"

namespace cbf_teleop {
namespace {

constexpr double kMaxTiltLimit_rad = 60.0 * kDegToRad;

/// The model `params` names, built on `barriers` (to which it may append the barriers it
/// derives). Start-up only: allocates.
std::unique_ptr<BarrierModel> makeBarrierModel(const RectifierParams& params, double thrust_min_n,
                                               double thrust_max_n,
                                               std::vector<NamedBarrier>* barriers) {
  if (params.barrier_model == BarrierModelKind::kPaperEcbf) {
    return std::make_unique<PaperEcbfModel>(params.attitude_lag_compensation_s);
  }
  const double m = params.acceleration_map.mass_kg;
  if (params.barrier_model == BarrierModelKind::kRobustBraking) {
    const ConfiguredVehicle vehicle{m, thrust_min_n, thrust_max_n, params.max_tilt_rad,
                                    params.thrust_map};
    return std::make_unique<RobustBrakingModel>(params.braking, params.robust, vehicle, barriers);
  }
  AccelerationLimits limits;
  limits.horizontal_mps2 = kGravity_mps2 * std::tan(params.max_tilt_rad);
  limits.up_mps2 = thrust_max_n * std::cos(params.max_tilt_rad) / m - kGravity_mps2;
  limits.down_mps2 = kGravity_mps2 - thrust_min_n / m;
  return std::make_unique<BrakingModel>(params.braking, limits, barriers);
}

}  // namespace

const char* toString(BarrierModelKind kind) {
  switch (kind) {
    case BarrierModelKind::kPaperEcbf:
      return "paper_ecbf";
    case BarrierModelKind::kBraking:
      return "braking";
    case BarrierModelKind::kRobustBraking:
      return "robust_braking";
  }
  return "unknown";
}

bool parseBarrierModelKind(const std::string& name, BarrierModelKind* kind) {
  return parseEnumName(
      name,
      {BarrierModelKind::kPaperEcbf, BarrierModelKind::kBraking, BarrierModelKind::kRobustBraking},
      kind);
}

std::vector<std::string> RectifierParams::validate() const {
  std::vector<std::string> errors = thrust_map.validate();
  for (std::string& e : errors) e = "vehicle.thrust_map." + e;
  const AccelerationMap& m = acceleration_map;
  if (!above(0.0).contains(m.mass_kg)) {
    errors.push_back("vehicle.mass_kg: must be finite and > 0");
  }
  checkRange("rectifier.max_compensated_tilt_deg", m.max_compensated_tilt_rad,
             openRange(0.0, kPi / 2).shownIn(kRadToDeg, ""), &errors);
  checkRange("vehicle.max_tilt_deg", max_tilt_rad,
             openClosedRange(0.0, kMaxTiltLimit_rad).shownIn(kRadToDeg, ""), &errors);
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
  checkRange("rectifier.attitude_lag_compensation_s", attitude_lag_compensation_s,
             closedRange(0.0, 0.5), &errors);
  if (barrier_model != BarrierModelKind::kPaperEcbf) {
    for (std::string& e : braking.validate()) errors.push_back(std::move(e));
  }
  if (barrier_model == BarrierModelKind::kRobustBraking) {
    for (std::string& e : robust.validate()) errors.push_back(std::move(e));
  }
  if (qp.max_iterations < 4) errors.push_back("rectifier.qp.max_iterations: must be >= 4");
  if (!closedOpenRange(0.0, 1e-3).contains(qp.feasibility_tolerance)) {
    errors.push_back("rectifier.qp.feasibility_tolerance: must be in [0, 1e-3)");
  }
  if (!openRange(0.0, 1e-2).contains(qp.relaxation_tolerance)) {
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
  model_ = makeBarrierModel(params_, thrust_min_n_, thrust_max_n_, &barriers_);
  reset();
}

void Rectifier::reset() {
  model_->reset();
  engaged_.fill(false);
  has_warm_ = false;
}

void Rectifier::addInputLimitRows(double yaw_rad, double tilt_measured_rad, double max_tilt_rad,
                                  double thrust_scale, QpProblem* problem) const {
  const AccelerationMap& map = params_.acceleration_map;
  const double c = std::cos(yaw_rad);
  const double s = std::sin(yaw_rad);
  const Eigen::Vector3d forward(c, s, 0.0);  // a_x' = forward·a
  const Eigen::Vector3d left(-s, c, 0.0);    // a_y' = left·a
  const double tan_max = std::tan(max_tilt_rad);
  const double m = map.mass_kg;

  if (map.model == AttitudeModel::kSmallAngle) {
    // eq. (6): |a_x'| = g|θ| ≤ g·θ_max, |a_y'| = g|φ| ≤ g·θ_max.
    const double limit = kGravity_mps2 * max_tilt_rad;
    problem->addRow(forward, limit);
    problem->addRow(-forward, limit);
    problem->addRow(left, limit);
    problem->addRow(-left, limit);
  } else {
    // t ∥ R·e₃: |t_y'| = t_z·tan φ and |t_x'| = t_z·tan θ / cos φ, with t_z = a_z + g.
    // Rows a·(±dir) − T·a_z ≤ T·g contain every |φ|, |θ| ≤ θ_max (see RectifierParams).
    const double t_roll = tan_max;
    const double t_pitch = tan_max / std::cos(max_tilt_rad);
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
    kappa_low = std::cos(max_tilt_rad) * std::cos(max_tilt_rad);
  }
  const double f_max = thrust_scale * thrust_max_n_;
  const double f_min = thrust_scale * thrust_min_n_;
  problem->addRow(Eigen::Vector3d::UnitZ(), kappa_high * f_max / m - kGravity_mps2);
  problem->addRow(-Eigen::Vector3d::UnitZ(), kGravity_mps2 - kappa_low * f_min / m);
}

void Rectifier::step(const CrazyflieCommand& pilot, const VehicleState& state, double t_s,
                     RectifierResult* out, const StepLimits& limits) {
  RectifierResult& r = *out;
  r = RectifierResult{};
  r.num_barriers = static_cast<int>(barriers_.size());
  r.input_valid = finite(pilot) && finite(state);
  if (limits.max_tilt_rad > 0.0 && limits.max_tilt_rad < params_.max_tilt_rad) {
    r.limits.max_tilt_rad = limits.max_tilt_rad;
  }
  if (std::isfinite(state.barrier_margin_m) && state.barrier_margin_m > 0.0) {
    r.barrier_margin_m = state.barrier_margin_m;
  }
  double max_tilt = std::min(params_.max_tilt_rad, r.limits.max_tilt_rad);
  if (r.input_valid) {
    const AccelerationMap& map = params_.acceleration_map;
    const BarrierPrediction& prediction = model_->predict(t_s, state, pilot.yaw_rate_radps);
    max_tilt = std::min(max_tilt, prediction.max_tilt_rad);
    r.prediction_horizon_xy_s = prediction.horizon_xy_s;
    r.prediction_horizon_z_s = prediction.horizon_z_s;
    r.predicted_position_m = prediction.position_m;
    r.predicted_velocity_mps = prediction.velocity_mps;
    r.disturbance_mps2 = prediction.disturbance_mps2;
    r.thrust_scale = prediction.thrust_scale;
    r.mapped_yaw_rad = prediction.yaw_rad;
    r.yaw_rate_capped = prediction.yaw_rate_capped;
    const double yaw = prediction.yaw_rad;
    r.pilot = AttitudeThrust{pilot.roll_rad, pilot.pitch_rad,
                             r.thrust_scale * pwmToThrust(params_.thrust_map, pilot.thrust_pwm)};
    r.u_mps2 = map.toAcceleration(r.pilot, yaw, state.tilt_rad);
    const AttitudeThrust hover = map.toAttitude(-prediction.disturbance_mps2, yaw, 0.0);
    r.hover_thrust_pwm = thrustToPwm(params_.thrust_map, hover.thrust_n / r.thrust_scale);

    QpProblem problem;
    problem.target = r.u_mps2;
    problem.weight = params_.qp_weight;
    addInputLimitRows(yaw, state.tilt_rad, max_tilt, prediction.thrust_scale, &problem);
    addBarrierRows(state, r.barrier_margin_m, &problem, &r);
    solve(problem, &r);
    toCommand(pilot, state, prediction, max_tilt, &r);
  } else {
    holdLevel(&r);
    has_warm_ = false;
  }
  model_->commandSent(t_s, r.u_hat_mps2, r.command);
}

void Rectifier::holdLevel(RectifierResult* r) const {
  r->command = CrazyflieCommand{0.0, 0.0, 0.0, hover_pwm_};
  r->rectified = AttitudeThrust{0.0, 0.0, pwmToThrust(params_.thrust_map, hover_pwm_)};
  r->hover_thrust_pwm = hover_pwm_;
  r->overridden = true;
}

void Rectifier::addBarrierRows(const VehicleState& state, double margin_m, QpProblem* problem,
                               RectifierResult* r) {
  bool layout_changed = false;
  for (int i = 0; i < r->num_barriers; ++i) {
    const BarrierRows rows = model_->rows(i, barriers_[i], state, margin_m);
    BarrierStatus& status = r->barriers[i];
    status.h_m = rows.row[0].h;
    status.h_dot_mps = rows.row[0].h_dot;
    // Engaged once the vehicle is inside, margin or not: a margin that grows while coasting must
    // not keep an unengaged barrier unengaged.
    const bool position_barrier = barriers_[i].barrier.shape != BarrierShape::kHorizontalSpeed;
    if (!engaged_[i] && rows.row[0].h + (position_barrier ? margin_m : 0.0) >= 0.0) {
      engaged_[i] = true;
      layout_changed = true;
    }
    status.engaged = engaged_[i];
    // A row with no gradient (the speed limit at rest, a super-ellipsoid's centre) cannot be
    // changed by û: leaving it out is exact when b ≥ 0 and the only choice when b < 0.
    if (!engaged_[i] || !(rows.row[0].a.squaredNorm() > 1e-24)) continue;
    for (int k = 0; k < rows.count && problem->num_rows < kQpMaxRows; ++k) {
      row_to_barrier_[problem->num_rows] = i;
      problem->addRow(rows.row[k].a, rows.row[k].b);
    }
  }
  r->num_qp_rows = problem->num_rows;
  if (layout_changed) has_warm_ = false;
}

void Rectifier::solve(const QpProblem& problem, RectifierResult* r) {
  r->qp = solveQpRelaxed(problem, kInputLimitRows, params_.qp, has_warm_ ? &warm_ : nullptr);
  warm_ = r->qp.active;
  has_warm_ = r->qp.status == QpStatus::kOptimal || r->qp.status == QpStatus::kRelaxed;
  for (int k = 0; k < r->qp.active.size; ++k) {
    const int row = r->qp.active.rows[k];
    if (row >= kInputLimitRows) {
      BarrierStatus& status = r->barriers[row_to_barrier_[row]];
      status.active = true;
      status.multiplier = r->qp.active.multipliers[k];
    }
  }
}

void Rectifier::toCommand(const CrazyflieCommand& pilot, const VehicleState& state,
                          const BarrierPrediction& prediction, double max_tilt_rad,
                          RectifierResult* r) const {
  const AccelerationMap& map = params_.acceleration_map;
  const double yaw = prediction.yaw_rad;
  const double scale = r->thrust_scale;
  const bool pilot_within_tilt =
      std::fabs(pilot.roll_rad) <= max_tilt_rad && std::fabs(pilot.pitch_rad) <= max_tilt_rad;
  if (r->qp.active.size == 0 && r->qp.status == QpStatus::kOptimal && pilot_within_tilt) {
    // Nothing binds: the pilot's own command, bit for bit (the PWM within its range, the yaw
    // rate as the model capped it).
    r->u_hat_mps2 = r->u_mps2;
    r->rectified = r->pilot;
    r->command = pilot;
    r->command.yaw_rate_radps = prediction.yaw_rate_radps;
    r->command.thrust_pwm =
        std::clamp(pilot.thrust_pwm, params_.thrust_map.pwm_min, params_.thrust_map.pwm_max);
    r->overridden = r->command.thrust_pwm != pilot.thrust_pwm;
    return;
  }
  r->u_hat_mps2 = r->qp.x;
  if (map.model == AttitudeModel::kExact && !map.thrust_from_measured_tilt) {
    // The linear thrust row bounds only t_z, but here F = m‖t‖. Where that exceeds F_max the
    // motors saturate: keep the direction (the angles) and report the t they deliver.
    const double t_max = scale * thrust_max_n_ / map.mass_kg;
    const Eigen::Vector3d t = r->u_hat_mps2 + kGravity_mps2 * Eigen::Vector3d::UnitZ();
    if (t.norm() > t_max) {
      r->u_hat_mps2 = t * (t_max / t.norm()) - kGravity_mps2 * Eigen::Vector3d::UnitZ();
      r->thrust_saturated = true;
    }
  }
  r->rectified = map.toAttitude(r->u_hat_mps2, yaw, state.tilt_rad);
  // The exact model's pitch rows admit up to atan(tan θ_max / cos θ_max) (see RectifierParams):
  // never send more than θ_max; û is then what the clamped angles give.
  r->tilt_clamped = std::fabs(r->rectified.roll_rad) > max_tilt_rad ||
                    std::fabs(r->rectified.pitch_rad) > max_tilt_rad;
  if (r->tilt_clamped) {
    r->rectified.roll_rad = std::clamp(r->rectified.roll_rad, -max_tilt_rad, max_tilt_rad);
    r->rectified.pitch_rad = std::clamp(r->rectified.pitch_rad, -max_tilt_rad, max_tilt_rad);
    if (map.model == AttitudeModel::kExact && !map.thrust_from_measured_tilt) {
      // Here t_z = F·cos φ·cos θ / m: keep the QP's vertical acceleration at the clamped angles
      // (the same F would climb; in the tube it overshot the ceiling by 1.5 mm).
      const double share = std::cos(r->rectified.roll_rad) * std::cos(r->rectified.pitch_rad);
      r->rectified.thrust_n = std::min(scale * thrust_max_n_,
                                       map.mass_kg * (r->u_hat_mps2.z() + kGravity_mps2) / share);
    }
    r->u_hat_mps2 = map.toAcceleration(r->rectified, yaw, state.tilt_rad);
  }
  r->command.roll_rad = r->rectified.roll_rad;
  r->command.pitch_rad = r->rectified.pitch_rad;
  r->command.yaw_rate_radps = prediction.yaw_rate_radps;
  // The map's PWM for the thrust the vehicle really gets per unit of it.
  r->command.thrust_pwm = thrustToPwm(params_.thrust_map, r->rectified.thrust_n / scale);
  r->rectified.thrust_n = scale * pwmToThrust(params_.thrust_map, r->command.thrust_pwm);
  r->overridden = r->command.roll_rad != pilot.roll_rad ||
                  r->command.pitch_rad != pilot.pitch_rad ||
                  r->command.thrust_pwm != pilot.thrust_pwm;
}

}  // namespace cbf_teleop
