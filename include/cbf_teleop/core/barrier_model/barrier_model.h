// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
#pragma once

#include <Eigen/Core>

#include <array>
#include <cstdint>
#include <limits>
#include <string>

#include "cbf_teleop/core/barrier.h"
#include "cbf_teleop/core/command.h"
#include "cbf_teleop/core/constraint_set.h"
#include "cbf_teleop/core/vehicle_state.h"

namespace cbf_teleop {

/// Which model turns a position barrier into QP rows (rectifier.barrier_model). Each is a
/// BarrierModel in this folder; the rectifier holds one and does not branch on which.
enum class BarrierModelKind : std::uint8_t {
  /// The paper's eq. (10): an ECBF of the double integrator, û acting instantly, with the
  /// first-order lag prediction of attitude_lag_compensation_s (paper_ecbf.h). Kept to
  /// reproduce the paper.
  kPaperEcbf,
  /// The braking barrier on the state predicted over a pure delay with the commands in flight,
  /// an additive disturbance observer, and derived speed limits (braking.h).
  kBraking,
  /// The braking barrier on the state predicted from the measured attitude through the
  /// identified attitude loop (a lag with a dead time) at the slowest timing the configuration
  /// allows, a thrust scale and a horizontal bias learned from the measured attitude, the
  /// heading the command will be realised at, a robust margin near the zero set, a yaw-rate cap
  /// near walls and a touchdown barrier at the ground it took off from (robust_braking.h).
  kRobustBraking,
};

/// "paper_ecbf", "braking", "robust_braking"; never null.
const char* toString(BarrierModelKind kind);
/// The inverse of toString(); false (and *kind untouched) for anything else or a null pointer.
bool parseBarrierModelKind(const std::string& name, BarrierModelKind* kind);

/// Where a barrier model judges the barriers at one step, and what it believes of the vehicle.
struct BarrierPrediction {
  /// How far ahead [s] the horizontal and the vertical position are judged.
  double horizon_xy_s = 0.0;
  double horizon_z_s = 0.0;
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();    ///< Where [m, world].
  Eigen::Vector3d velocity_mps = Eigen::Vector3d::Zero();  ///< With this velocity [m/s].
  /// The bias d̂ [m/s², world] the model believes acts on top of û: the vehicle's acceleration
  /// is û + d̂ (the rows already contain it).
  Eigen::Vector3d disturbance_mps2 = Eigen::Vector3d::Zero();
  /// The vehicle's thrust per weight over the configured one (mass and eq. (13)): the rectifier
  /// divides the PWM's thrust by it and multiplies what a PWM gives by it.
  double thrust_scale = 1.0;
  /// The largest thrust scale a limit may count on (≤ thrust_scale while it is uncertain).
  double thrust_scale_low = 1.0;
  /// The heading [rad] û is mapped to roll and pitch with: where the vehicle will point when the
  /// tilt is realised (the measured yaw for the models that do not predict it).
  double yaw_rad = 0.0;
  /// The yaw rate [rad/s] to send (the pilot's, or capped near a wall).
  double yaw_rate_radps = 0.0;
  bool yaw_rate_capped = false;  ///< yaw_rate_radps is below the pilot's.
  /// A roll and pitch limit the model asks for [rad] (+∞: none).
  double max_tilt_rad = std::numeric_limits<double>::infinity();
};

/// Most rows one barrier may add to the QP.
constexpr int kMaxRowsPerBarrier = 2;

/// h, ∇h, ∇²h of a position barrier at position_m with its zero set margin_m [m] further
/// inside: the value h − margin_m (see StepLimits).
inline BarrierValue evaluateBarrier(const Barrier& barrier, const Eigen::Vector3d& position_m,
                                    double margin_m) {
  BarrierValue v = evaluateBarrier(barrier, position_m);
  v.h -= margin_m;
  return v;
}

/// The QP rows of one barrier, each a·û ≤ b in the rectified acceleration û [m/s², world].
/// row[0].h and row[0].h_dot are what ~status reports for the barrier (h at the prediction).
struct BarrierRows {
  int count = 0;
  std::array<EcbfRow, kMaxRowsPerBarrier> row{};
};

/// A model of how the vehicle responds to the rectified acceleration, and the barrier rows that
/// follow from it. The rectifier calls, once per step: predict(), then rows() for each barrier,
/// then commandSent() with what it sent. No allocation, no exception, no I/O in any of them.
class BarrierModel {
 public:
  virtual ~BarrierModel() = default;

  /// Forgets every command and everything learned (arming).
  virtual void reset() = 0;

  /// Takes the estimate at t_s [s] (learning from it what the model learns) and the pilot's yaw
  /// rate [rad/s], and predicts where the barriers are judged. The reference stays valid until
  /// the next call.
  virtual const BarrierPrediction& predict(double t_s, const VehicleState& state,
                                           double yaw_rate_radps) = 0;

  /// The rows of barrier `index` (of the barriers the model was built with, as the rectifier
  /// lists them) at this step's prediction; `state` is the estimate predict() was given. A
  /// position barrier is judged as h − margin_m (margin_m ≥ 0: StepLimits::barrier_margin_m).
  virtual BarrierRows rows(int index, const NamedBarrier& barrier, const VehicleState& state,
                           double margin_m) const = 0;

  /// The acceleration û [m/s², world] the command sent at t_s realises (zero for a level
  /// hover: an invalid step), and the command itself.
  virtual void commandSent(double t_s, const Eigen::Vector3d& u_hat_mps2,
                           const CrazyflieCommand& command) = 0;
};

}  // namespace cbf_teleop
