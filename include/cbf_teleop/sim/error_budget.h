// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
#pragma once

#include <Eigen/Core>

#include <array>
#include <string>
#include <vector>

#include "cbf_teleop/sim/closed_loop.h"

namespace cbf_teleop {

/// Where the rectifier's prediction differs from what the vehicle does, split by source. The
/// rectifier judges each barrier at the state it predicts one horizon H ahead
/// (RectifierResult::predicted_velocity_mps, H = prediction_horizon_xy_s / _z_s) from its
/// estimate v̂ of the velocity now. The error of that prediction,
///   v_true(t + H) − v_pred(t + H) = δv + e·H,
/// is the estimate's error now, δv = v_true(t) − v̂(t) (mocap latency and noise, the filter), and
/// e, the mean acceleration over the horizon that the model left out:
///   e = ((v_true(t + H) − v_true(t)) − (v_pred − v̂)) / H.
/// e is split along a chain of accelerations that runs from the truth to the model, each link one
/// thing the model gets wrong, so that the parts add up to e exactly:
///   a_true  = (R·b·F + F_wind + F_drag)/m − g·e₃                the simulated vehicle
///   A1      = R·e₃·F/m − g·e₃                                   kTrim: R(b − e₃)F/m, kWind
///   A2      = R·e₃·F̃/m_c − g·e₃, F̃ the configured map's thrust   kThrustMass
///   A3      = the command sent D_true ago at the yaw now         kLag (with a_true's variation
///                                                                within each control step)
///   A4      = the same command at the yaw it was mapped with     kYaw
///   A5      = the command sent D_configured ago                  kLatency
/// and then kModel = (∫A5 − (v_pred − v̂))/H + d̂ (what the rectifier's own prediction adds or
/// leaves out beyond the commands) and kObserver = −d̂ (the disturbance estimate it adds). Here b
/// is the thrust axis in the body frame (trim), m and F the true mass and rotor thrusts, m_c the
/// configured mass, D = radio latency + the configured time constant (attitude loop for x and y,
/// motors for z), D_true with the true radio latency. Commands are the ones sent to the vehicle,
/// mapped with the exact thrust-vector relation a = R(φ, θ, ψ)·e₃·F/m_c − g·e₃.
///
/// By the input-to-state-safety bound of a first-order CBF (Kolathaya & Ames, L-CSS 2019), a
/// constant e along a braking row's normal settles the vehicle e/(α·k) outside, and a constant δv
/// δv/k outside (α, k of BrakingGains).
enum class BudgetSource : int {
  kTrim = 0,
  kWind,
  kThrustMass,
  kLag,
  kYaw,
  kLatency,
  kModel,
  kObserver,
};
constexpr int kBudgetSources = 8;

/// Short column names of the sources, in BudgetSource order.
const char* budgetSourceName(BudgetSource source);

/// One step's budget, along the outward normal −∇h/‖∇h‖ of the barrier nearest to the vehicle
/// (true position): > 0 pushes out of the set [m/s²].
struct BudgetStep {
  double t_s = 0.0;
  int barrier = -1;                                  ///< Index into the flight's barriers.
  double h_m = 0.0;                                  ///< Its h at the true position [m].
  double horizon_s = 0.0;                            ///< H used for it (horizontal or vertical).
  bool row_active = false;                           ///< Its row was in the QP's active set at t.
  double total_mps2 = 0.0;                           ///< e.
  std::array<double, kBudgetSources> source_mps2{};  ///< The parts; they sum to total_mps2.
  double velocity_error_mps = 0.0;                   ///< δv.
};

/// Per-source statistics over a set of steps [m/s²].
struct BudgetStats {
  int steps = 0;
  /// The sources, then the total e [m/s²], then δv [m/s].
  std::array<double, kBudgetSources + 2> mean{};
  std::array<double, kBudgetSources + 2> rms{};
  std::array<double, kBudgetSources + 2> p95{};  ///< 95th percentile (positive: outward).
};

/// What one flight's budget came to.
struct FlightBudget {
  FlightSummary summary;
  std::vector<std::string> barrier_names;
  std::vector<BudgetStep> steps;  ///< Every armed step whose horizon ended inside the flight.
  /// Steps within near_m of the nearest barrier (or outside it).
  BudgetStats near;
  /// The steps of the second before the deepest point whose nearest barrier is the one exited.
  BudgetStats before_deepest;
  int deepest_barrier = -1;
  double deepest_m = 0.0;  ///< max(0, −min h) [m] of that barrier (ground truth).
  double deepest_time_s = 0.0;
  /// The first-order ISSf estimate of the depth from before_deepest's means of e and δv:
  /// (e/α + δv)/k with that barrier's α and k, or 0 if that is negative.
  double predicted_depth_m = 0.0;
};

/// Flies `config` and records its budget. near_m [m] > 0 selects BudgetStats::near.
/// Precondition: a barrier model with a prediction horizon (not the paper's ECBF).
FlightBudget measureFlightBudget(const ClosedLoopConfig& config, double near_m = 0.1);

/// How far before a wall [m] the rectifier first changes the command of a vehicle flying
/// straight at it at speed_mps [m/s] (> 0), level, with the pilot's hover command held: the
/// braking onset. The wall is a half-space x ≤ 0 (horizontal poles of PoleConfig as given),
/// approached from 3 m along +x at 1 m height at 100 Hz after arming on the ground below, with
/// the measured attitude level and the thrust of the commands sent; the vehicle is not moved by
/// the rectifier's answer. Returns +∞ when it is never changed before the wall.
double brakingOnset_m(const RectifierParams& params, double speed_mps);

/// Statistics over `steps` whose indices are listed.
BudgetStats budgetStats(const std::vector<BudgetStep>& steps, const std::vector<int>& which);

}  // namespace cbf_teleop
