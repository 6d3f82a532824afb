// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
#include "cbf_teleop/sim/error_budget.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <vector>

#include "cbf_teleop/core/attitude_map.h"

namespace cbf_teleop {
namespace {

/// One control step as recorded during the flight.
struct Sample {
  double t_s = 0.0;
  bool rectified = false;  ///< ARMED and the rectifier ran.
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d velocity_mps = Eigen::Vector3d::Zero();
  double yaw_true_rad = 0.0;
  Eigen::Vector3d trim = Eigen::Vector3d::Zero();      ///< R(b − e₃)F/m.
  Eigen::Vector3d wind = Eigen::Vector3d::Zero();      ///< (F_wind + F_drag)/m.
  Eigen::Vector3d thrust = Eigen::Vector3d::Zero();    ///< A1 − A2.
  Eigen::Vector3d a2 = Eigen::Vector3d::Zero();        ///< A2.
  Eigen::Vector3d a_sample = Eigen::Vector3d::Zero();  ///< a_true at t.
  // What the rectifier had and predicted.
  Eigen::Vector3d velocity_estimate_mps = Eigen::Vector3d::Zero();
  Eigen::Vector3d velocity_predicted_mps = Eigen::Vector3d::Zero();
  Eigen::Vector3d disturbance_mps2 = Eigen::Vector3d::Zero();
  double horizon_xy_s = 0.0;
  double horizon_z_s = 0.0;
  double yaw_used_rad = 0.0;  ///< The yaw the command was mapped with.
  CrazyflieCommand sent;      ///< What went to the radio at t.
  std::vector<bool> active;   ///< Per barrier: its row in the active set.
};

/// a = R(φ, θ, ψ)·e₃·F/m_c − g·e₃ of a command under the configured thrust map and mass.
Eigen::Vector3d commandAcceleration(const CrazyflieCommand& c, double yaw_rad,
                                    const RectifierParams& model) {
  const double f_per_m =
      pwmToThrust(model.thrust_map, c.thrust_pwm) / model.acceleration_map.mass_kg;
  return rotationZxy(c.roll_rad, c.pitch_rad, yaw_rad).col(2) * f_per_m -
         kGravity_mps2 * Eigen::Vector3d::UnitZ();
}

/// Index of the last sample sent at or before t_s, or −1.
int sentBy(const std::vector<Sample>& s, double t_s) {
  const auto it = std::upper_bound(s.begin(), s.end(), t_s + 1e-9,
                                   [](double t, const Sample& x) { return t < x.t_s; });
  return static_cast<int>(it - s.begin()) - 1;
}

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  const std::size_t k = static_cast<std::size_t>(std::floor(q * (v.size() - 1)));
  std::nth_element(v.begin(), v.begin() + k, v.end());
  return v[k];
}

/// The true state's side of one step: position, velocity and yaw, and the accelerations a_true,
/// A1 and A2 of the chain (error_budget.h) as the trim, the wind and drag, and the thrust and
/// mass link.
void recordTruth(const QuadrotorState& x, const Eigen::Vector3d& thrust_axis,
                 const QuadrotorSimParams& sim, const RectifierParams& model, Sample* s) {
  s->position_m = x.position_m;
  s->velocity_mps = x.velocity_mps;
  const Eigen::Matrix3d r = x.orientation.toRotationMatrix();
  s->yaw_true_rad = eulerZxyFromRotation(r).z();
  double f = 0.0;  // summed like f_model below, so that equal maps give equal thrusts
  for (int i = 0; i < 4; ++i) f += x.motor_thrust_n[i];
  const Eigen::Vector3d e3 = Eigen::Vector3d::UnitZ();
  s->trim = r * (thrust_axis - e3) * f / sim.mass_kg;
  const Eigen::Vector3d drag =
      -r * sim.body_linear_drag_n_per_mps.cwiseProduct(r.transpose() * x.velocity_mps);
  s->wind = (x.wind_force_n + drag) / sim.mass_kg;
  // The thrust the configured map gives each rotor's PWM, with the rotor's true lag.
  double f_model = 0.0;
  for (int i = 0; i < 4; ++i) {
    const double pwm = x.motor_pwm[i];
    const double truth = pwmToThrust(sim.thrust_map, pwm) / sim.thrust_map.num_rotors;
    const double configured = pwmToThrust(model.thrust_map, pwm) / model.thrust_map.num_rotors;
    f_model += truth > 0.0 ? x.motor_thrust_n[i] * (configured / truth) : 0.0;
  }
  const Eigen::Vector3d a1 = r.col(2) * f / sim.mass_kg - kGravity_mps2 * e3;
  s->a2 = r.col(2) * f_model / model.acceleration_map.mass_kg - kGravity_mps2 * e3;
  s->thrust = a1 - s->a2;
  s->a_sample = s->trim + s->wind + a1;
}

/// The rectifier's side of one step: the command sent, the estimate it was given and, when it
/// ran armed, what it predicted, its disturbance estimate, its horizons and its active rows.
void recordRectifier(const ClosedLoopStep& step, int num_barriers, Sample* s) {
  s->sent = step.decision->command;
  if (step.estimate != nullptr) {
    s->velocity_estimate_mps = step.estimate->velocity_mps;
    s->yaw_used_rad = step.estimate->yaw_rad;
  }
  if (s->rectified) {
    const RectifierResult& res = *step.result;
    s->velocity_predicted_mps = res.predicted_velocity_mps;
    s->disturbance_mps2 = res.disturbance_mps2;
    s->yaw_used_rad = res.mapped_yaw_rad;
    s->horizon_xy_s = res.prediction_horizon_xy_s;
    s->horizon_z_s = res.prediction_horizon_z_s;
    s->active.resize(num_barriers);
    for (int i = 0; i < num_barriers; ++i) s->active[i] = res.barriers[i].active;
  }
}

/// Flies `config` on the closed loop and records every control step.
std::vector<Sample> recordFlight(const ClosedLoopConfig& config, FlightSummary* summary) {
  const QuadrotorSimParams& sim = config.sim;
  const int num_barriers = static_cast<int>(config.barriers.size());
  const Eigen::Vector3d thrust_axis =
      rotationZxy(sim.thrust_axis_tilt_rad.x(), sim.thrust_axis_tilt_rad.y(), 0.0).col(2);
  std::vector<Sample> samples;
  samples.reserve(static_cast<std::size_t>(config.duration_s * config.control_rate_hz) + 2);
  *summary = runClosedLoop(config, [&](const ClosedLoopStep& step) {
    Sample s;
    s.t_s = step.t_s;
    s.rectified = step.result != nullptr && step.decision->mode == FlightMode::kArmed;
    recordTruth(*step.truth, thrust_axis, sim, config.rectifier, &s);
    recordRectifier(step, num_barriers, &s);
    samples.push_back(std::move(s));
  });
  return samples;
}

/// Per sample: when the armed stretch it is in began, +∞ while not armed. Commands sent before
/// that are not the rectifier's.
std::vector<double> armedSince(const std::vector<Sample>& samples) {
  double armed_since = std::numeric_limits<double>::infinity();
  std::vector<double> armed_from(samples.size(), armed_since);
  for (std::size_t k = 0; k < samples.size(); ++k) {
    if (!samples[k].rectified) {
      armed_since = std::numeric_limits<double>::infinity();
    } else if (!std::isfinite(armed_since)) {
      armed_since = samples[k].t_s;
    }
    armed_from[k] = armed_since;
  }
  return armed_from;
}

/// How long a command takes to act, per axis (x and y through the attitude loop, z through the
/// motors): D as the rectifier's braking model configures it and D_true with the flight's true
/// radio latency.
struct CommandDelays {
  std::array<double, 3> configured_s{};
  std::array<double, 3> true_s{};
  double max_s = 0.0;  ///< The longest of them.
};

CommandDelays commandDelays(const BrakingModelParams& bp, double radio_latency_s) {
  CommandDelays d;
  d.configured_s = {bp.horizontalDelayS(), bp.horizontalDelayS(), bp.verticalDelayS()};
  d.true_s = {radio_latency_s + bp.attitude_time_constant_s,
              radio_latency_s + bp.attitude_time_constant_s,
              radio_latency_s + bp.motor_time_constant_s};
  d.max_s = std::max({d.configured_s[0], d.configured_s[2], d.true_s[0], d.true_s[2]});
  return d;
}

/// Per step, the links of the chain that come from the commands sent: A2 − A3 (with the step's
/// mean true acceleration), A3 − A4, A4 − A5, and A5 itself. The last sample has none.
struct CommandLinks {
  std::vector<Eigen::Vector3d> lag, yaw, latency, a5;
  std::vector<Eigen::Vector3d> a_mean;  ///< The true velocity's change over the step / its length.
  /// Armed, and every command the step's links look up was sent since the arming.
  std::vector<bool> lookups_armed;
};

CommandLinks commandLinks(const std::vector<Sample>& samples, const std::vector<double>& armed_from,
                          const CommandDelays& delays, const RectifierParams& model) {
  const int n = static_cast<int>(samples.size());
  CommandLinks links;
  links.lag.resize(n);
  links.yaw.resize(n);
  links.latency.resize(n);
  links.a5.resize(n);
  links.a_mean.resize(n);
  links.lookups_armed.assign(n, false);
  for (int k = 0; k + 1 < n; ++k) {
    const Sample& s = samples[k];
    const double dt = samples[k + 1].t_s - s.t_s;
    links.a_mean[k] = (samples[k + 1].velocity_mps - s.velocity_mps) / dt;
    links.lookups_armed[k] = s.rectified && s.t_s - delays.max_s >= armed_from[k];
    // An axis whose command was sent before the flight began keeps zeros: the step's links are
    // then not armed, and no budget step integrates over them.
    Eigen::Vector3d a3 = Eigen::Vector3d::Zero(), a4 = a3, a5 = a3;
    for (int axis = 0; axis < 3; ++axis) {
      const int i_true = sentBy(samples, s.t_s - delays.true_s[axis]);
      const int i_cfg = sentBy(samples, s.t_s - delays.configured_s[axis]);
      if (i_true < 0 || i_cfg < 0) {
        links.lookups_armed[k] = false;
        continue;
      }
      const Sample& c_true = samples[i_true];
      const Sample& c_cfg = samples[i_cfg];
      a3[axis] = commandAcceleration(c_true.sent, s.yaw_true_rad, model)[axis];
      a4[axis] = commandAcceleration(c_true.sent, c_true.yaw_used_rad, model)[axis];
      a5[axis] = commandAcceleration(c_cfg.sent, c_cfg.yaw_used_rad, model)[axis];
    }
    links.lag[k] = links.a_mean[k] - s.a_sample + s.a2 - a3;
    links.yaw[k] = a3 - a4;
    links.latency[k] = a4 - a5;
    links.a5[k] = a5;
  }
  return links;
}

/// The position barrier nearest to a point (smallest h) among those the flight has been inside
/// of once.
struct NearestBarrier {
  int index = -1;  ///< −1: none.
  double h_m = std::numeric_limits<double>::infinity();
  Eigen::Vector3d gradient = Eigen::Vector3d::Zero();
};

/// `engaged` (one per barrier) is updated with the barriers whose h ≥ 0 at position_m.
NearestBarrier nearestEngagedBarrier(const std::vector<NamedBarrier>& barriers,
                                     const Eigen::Vector3d& position_m,
                                     std::vector<bool>* engaged) {
  NearestBarrier nearest;
  for (int i = 0; i < static_cast<int>(barriers.size()); ++i) {
    const Barrier& b = barriers[i].barrier;
    if (b.shape == BarrierShape::kHorizontalSpeed) continue;
    const BarrierValue v = evaluateBarrier(b, position_m);
    if (v.h >= 0.0) (*engaged)[i] = true;
    if ((*engaged)[i] && v.h < nearest.h_m) {
      nearest.index = i;
      nearest.h_m = v.h;
      nearest.gradient = v.gradient;
    }
  }
  return nearest;
}

/// One step's prediction error per axis over its horizon, split into the chain's parts [m/s²].
struct HorizonError {
  Eigen::Matrix<double, 3, kBudgetSources> parts = Eigen::Matrix<double, 3, kBudgetSources>::Zero();
  Eigen::Vector3d total = Eigen::Vector3d::Zero();           ///< e.
  Eigen::Vector3d velocity_error = Eigen::Vector3d::Zero();  ///< δv [m/s].
  /// Every step in the horizon had armed links, and the flight lasted past it.
  bool complete = true;
};

/// Integrates each link of step k over [t, t + H] per axis, piecewise constant per control step.
HorizonError horizonError(const std::vector<Sample>& samples, const CommandLinks& links, int k,
                          const std::array<double, 3>& horizon_s) {
  const int n = static_cast<int>(samples.size());
  const Sample& s = samples[k];
  HorizonError e;
  for (int axis = 0; axis < 3 && e.complete; ++axis) {
    const double h = horizon_s[axis];
    const double end = s.t_s + h;
    double integral_a5 = 0.0, v_end = s.velocity_mps[axis];
    int j = k;
    for (; j + 1 < n && samples[j].t_s < end - 1e-12; ++j) {
      const double w = std::min(samples[j + 1].t_s, end) - samples[j].t_s;
      if (!links.lookups_armed[j]) e.complete = false;
      const Sample& q = samples[j];
      e.parts(axis, static_cast<int>(BudgetSource::kTrim)) += w * q.trim[axis];
      e.parts(axis, static_cast<int>(BudgetSource::kWind)) += w * q.wind[axis];
      e.parts(axis, static_cast<int>(BudgetSource::kThrustMass)) += w * q.thrust[axis];
      e.parts(axis, static_cast<int>(BudgetSource::kLag)) += w * links.lag[j][axis];
      e.parts(axis, static_cast<int>(BudgetSource::kYaw)) += w * links.yaw[j][axis];
      e.parts(axis, static_cast<int>(BudgetSource::kLatency)) += w * links.latency[j][axis];
      integral_a5 += w * links.a5[j][axis];
      v_end += w * links.a_mean[j][axis];
    }
    if (samples[j].t_s < end - 1e-9) e.complete = false;  // the flight ended first
    const double v_pred = s.velocity_predicted_mps[axis];
    const double v_hat = s.velocity_estimate_mps[axis];
    e.velocity_error[axis] = s.velocity_mps[axis] - v_hat;
    const double observer = -s.disturbance_mps2[axis] * h;
    e.parts(axis, static_cast<int>(BudgetSource::kObserver)) = observer;
    e.parts(axis, static_cast<int>(BudgetSource::kModel)) =
        integral_a5 - (v_pred - v_hat) - observer;
    e.parts.row(axis) /= h;
    e.total[axis] = ((v_end - s.velocity_mps[axis]) - (v_pred - v_hat)) / h;
  }
  return e;
}

/// The step's budget along the outward normal of its nearest barrier.
BudgetStep alongOutwardNormal(const Sample& s, const NearestBarrier& nearest,
                              const std::array<double, 3>& horizon_s, const HorizonError& e) {
  const Eigen::Vector3d outward = -nearest.gradient.normalized();
  BudgetStep b;
  b.t_s = s.t_s;
  b.barrier = nearest.index;
  b.h_m = nearest.h_m;
  b.horizon_s = std::fabs(outward.z()) > std::sqrt(0.5) ? horizon_s[2] : horizon_s[0];
  b.row_active = !s.active.empty() && s.active[nearest.index];
  b.total_mps2 = outward.dot(e.total);
  b.velocity_error_mps = outward.dot(e.velocity_error);
  for (int c = 0; c < kBudgetSources; ++c) b.source_mps2[c] = outward.dot(e.parts.col(c));
  return b;
}

/// The budget of every armed step near a position barrier whose horizon ended inside the flight
/// (FlightBudget::steps); `near_steps` gets the indices of those within near_m of theirs.
void attributeSteps(const ClosedLoopConfig& config, const std::vector<Sample>& samples,
                    const CommandLinks& links, double near_m, std::vector<BudgetStep>* steps,
                    std::vector<int>* near_steps) {
  std::vector<bool> engaged(config.barriers.size(), false);
  for (int k = 0; k + 1 < static_cast<int>(samples.size()); ++k) {
    const Sample& s = samples[k];
    const NearestBarrier nearest = nearestEngagedBarrier(config.barriers, s.position_m, &engaged);
    if (nearest.index < 0 || !links.lookups_armed[k] || nearest.gradient.norm() < 1e-9) continue;
    const std::array<double, 3> horizon_s = {s.horizon_xy_s, s.horizon_xy_s, s.horizon_z_s};
    if (!(horizon_s[0] > 0.0) || !(horizon_s[2] > 0.0)) continue;
    const HorizonError e = horizonError(samples, links, k, horizon_s);
    if (!e.complete) continue;
    if (nearest.h_m < near_m) near_steps->push_back(static_cast<int>(steps->size()));
    steps->push_back(alongOutwardNormal(s, nearest, horizon_s, e));
  }
}

/// The first-order ISSf estimate (e/α + δv)/k of an exit's depth from the means of e and δv, with
/// the braking rate α and wall gain k of the barrier's axis; 0 if that is negative.
double issfDepth_m(const BrakingModelParams& bp, bool vertical, const BudgetStats& w) {
  const double alpha = vertical ? bp.vertical_rate_per_s : bp.horizontal_rate_per_s;
  const double k = vertical ? bp.vertical_wall_gain_per_s : bp.horizontal_wall_gain_per_s;
  return std::max(0.0, (w.mean[kBudgetSources] / alpha + w.mean[kBudgetSources + 1]) / k);
}

/// The deepest exit on ground truth, as FlightMonitor saw it: its barrier, depth and time, the
/// budget of the second before it, and what the ISSf bound makes of that budget.
void summariseDeepestExit(const ClosedLoopConfig& config, FlightBudget* out) {
  for (int i = 0; i < static_cast<int>(out->barrier_names.size()); ++i) {
    if (out->barrier_names[i] == out->summary.deepest_barrier) out->deepest_barrier = i;
  }
  if (out->deepest_barrier < 0) return;
  const BarrierRecord& r = out->summary.barriers[out->deepest_barrier];
  out->deepest_m = std::max(0.0, -r.min_h_m);
  out->deepest_time_s = r.min_h_time_s;
  std::vector<int> before;
  for (int i = 0; i < static_cast<int>(out->steps.size()); ++i) {
    const BudgetStep& b = out->steps[i];
    if (b.barrier == out->deepest_barrier && b.t_s <= out->deepest_time_s &&
        b.t_s >= out->deepest_time_s - 1.0) {
      before.push_back(i);
    }
  }
  out->before_deepest = budgetStats(out->steps, before);
  if (config.rectifier.barrier_model != BarrierModelKind::kPaperEcbf) {
    out->predicted_depth_m =
        issfDepth_m(config.rectifier.braking, config.barriers[out->deepest_barrier].vertical,
                    out->before_deepest);
  }
}

}  // namespace

const char* budgetSourceName(BudgetSource source) {
  switch (source) {
    case BudgetSource::kTrim:
      return "trim";
    case BudgetSource::kWind:
      return "wind";
    case BudgetSource::kThrustMass:
      return "thrust/mass";
    case BudgetSource::kLag:
      return "lag";
    case BudgetSource::kYaw:
      return "yaw";
    case BudgetSource::kLatency:
      return "latency";
    case BudgetSource::kModel:
      return "model";
    case BudgetSource::kObserver:
      return "observer";
  }
  return "?";
}

BudgetStats budgetStats(const std::vector<BudgetStep>& steps, const std::vector<int>& which) {
  BudgetStats s;
  s.steps = static_cast<int>(which.size());
  if (which.empty()) return s;
  for (int c = 0; c < kBudgetSources + 2; ++c) {
    std::vector<double> values;
    values.reserve(which.size());
    for (int i : which) {
      const BudgetStep& b = steps[i];
      values.push_back(c < kBudgetSources    ? b.source_mps2[c]
                       : c == kBudgetSources ? b.total_mps2
                                             : b.velocity_error_mps);
    }
    double sum = 0.0, sum2 = 0.0;
    for (double v : values) {
      sum += v;
      sum2 += v * v;
    }
    s.mean[c] = sum / values.size();
    s.rms[c] = std::sqrt(sum2 / values.size());
    s.p95[c] = percentile(values, 0.95);
  }
  return s;
}

FlightBudget measureFlightBudget(const ClosedLoopConfig& config, double near_m) {
  FlightBudget out;
  for (const NamedBarrier& b : config.barriers) out.barrier_names.push_back(b.name);
  const std::vector<Sample> samples = recordFlight(config, &out.summary);
  if (samples.size() < 2) return out;
  const CommandLinks links = commandLinks(
      samples, armedSince(samples), commandDelays(config.rectifier.braking, config.radio_latency_s),
      config.rectifier);
  std::vector<int> near_steps;
  attributeSteps(config, samples, links, near_m, &out.steps, &near_steps);
  out.near = budgetStats(out.steps, near_steps);
  summariseDeepestExit(config, &out);
  return out;
}

double brakingOnset_m(const RectifierParams& params, double speed_mps) {
  HalfSpaceSpec wall;
  wall.name = "wall";
  wall.normal = -Eigen::Vector3d::UnitX();
  wall.offset_m = 0.0;
  PoleConfig poles;
  poles.horizontal = {1.5, 1.5};
  poles.vertical = {8.0, 8.0};
  std::vector<NamedBarrier> barriers;
  buildBarriers({wall}, poles, &barriers);
  Rectifier rectifier(params, barriers);
  const double hover_pwm =
      thrustToPwm(params.thrust_map, params.acceleration_map.mass_kg * kGravity_mps2);
  const CrazyflieCommand hover{0.0, 0.0, 0.0, hover_pwm};
  const double dt = 0.01;
  VehicleState state;
  state.position_m = Eigen::Vector3d(-3.0, 0.0, 1.0);
  state.velocity_mps = Eigen::Vector3d(speed_mps, 0.0, 0.0);
  RectifierResult result;
  // Take off from the ground below (a model may take the ground from its first step), then
  // arrive hovering: a second at rest far away, so that the thrust acting is the hover's.
  VehicleState ground = state;
  ground.position_m.z() = 0.0;
  ground.velocity_mps.setZero();
  rectifier.step(hover, ground, 0.0, &result);
  for (int k = 1; k < 100; ++k) {
    VehicleState rest = state;
    rest.velocity_mps.setZero();
    rectifier.step(hover, rest, dt * k, &result);
  }
  for (int k = 100; state.position_m.x() < 0.0; ++k) {
    rectifier.step(hover, state, dt * k, &result);
    if (result.overridden) return -state.position_m.x();
    state.position_m.x() += speed_mps * dt;
  }
  return std::numeric_limits<double>::infinity();
}

}  // namespace cbf_teleop
