// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
#pragma once

#include <Eigen/Core>

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "cbf_teleop/core/attitude_map.h"
#include "cbf_teleop/core/command.h"
#include "cbf_teleop/core/command_history.h"
#include "cbf_teleop/core/constraint_set.h"
#include "cbf_teleop/core/qp.h"
#include "cbf_teleop/core/thrust_map.h"

namespace cbf_teleop {

/// Bound on rectifier.qp_weight: each entry within [1/this, this] and max/min ≤ this, so the
/// QP's Hessian has a condition number the solver's tolerances are meaningful for.
constexpr double kMaxQpWeightRatio = 1e3;

/// Which model turns a position barrier into a QP row.
enum class BarrierModel : std::uint8_t {
  /// The paper's eq. (10): an ECBF of the double integrator, û acting instantly, with the
  /// first-order lag prediction of attitude_lag_compensation_s. Kept to reproduce the paper.
  kPaperEcbf,
  /// The braking barrier of BrakingGains on the state predicted over the delay with the
  /// commands in flight (CommandHistory) and, as a second row, on the state now (which bounds
  /// how far the path to the predicted state dips across a curved zero set where the delay model
  /// is not exact), a_b a fraction of what the tilt and thrust limits give,
  /// and a speed limit derived for every keep-in cylinder: min(curvedWallSpeedLimit(), 0.1·R/D),
  /// the latter keeping the wall's turn over the delay D small (0.53 m/s for the paper's tube).
  kBraking,
};

/// The vehicle's timing and the tuning of BarrierModel::kBraking. Horizontal barriers are the
/// walls, the tube, spheres and obstacles; vertical ones the floor and ceiling half-spaces (as
/// PoleConfig splits them).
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
  /// The disturbance observer's time constant T [s], in [0.05, 10], or 0: none. It low-passes
  /// the difference between the estimated acceleration (Δv/Δt of successive estimates) and the
  /// command acting under the delay model into a bias d̂ [m/s², world] that the prediction and
  /// every row add to û: a heavier vehicle, a thrust map that is off, trim and steady wind.
  double disturbance_time_constant_s = 0.0;
  double max_disturbance_mps2 = 0.0;  ///< |d̂| per axis is clamped to this [m/s²], in [0, 5].

  /// The delay D [s] of x and y: radio latency + attitude time constant.
  double horizontalDelayS() const { return radio_latency_s + attitude_time_constant_s; }
  /// The delay D [s] of z: radio latency + motor time constant.
  double verticalDelayS() const { return radio_latency_s + motor_time_constant_s; }
};

/// Everything the rectifier needs to know about the vehicle and the QP. Physical and safety
/// values have no usable defaults: validate() rejects the zero-initialised struct.
struct RectifierParams {
  AccelerationMap acceleration_map;  ///< Model, mass, thrust from measured tilt (eq. (6)/(7)).
  ThrustMapParams thrust_map;        ///< eq. (13).
  /// Largest roll and largest pitch [rad] a rectified command may have, each in (0, 60°]. The
  /// QP's tilt rows are the tightest linear ones that contain every command with |φ|, |θ| ≤ it,
  /// so a pilot inside the limits is never changed by them. With AttitudeModel::kExact that
  /// contains pitch up to atan(tan θ_max / cos θ_max) at zero roll (33.7° for 30°); a rectified
  /// command beyond θ_max is clamped to it (Rectifier::step), so none is ever sent.
  double max_tilt_rad = 0.0;
  BarrierModel barrier_model = BarrierModel::kPaperEcbf;
  BrakingModelParams braking;  ///< Used (and validated) with BarrierModel::kBraking only.
  /// τ [s] of the onboard attitude loop, in [0, 0.5]. The barriers are evaluated τ ahead: the
  /// position moves with the velocity, horizontally also with the rectified acceleration passed
  /// through a first-order lag τ (what the vehicle is producing). 0 = the paper's instantaneous
  /// double integrator.
  double attitude_lag_compensation_s = 0.0;
  /// Diagonal weight of ‖û − u‖² (eq. (11)): entries in [1/kMaxQpWeightRatio,
  /// kMaxQpWeightRatio], max/min ≤ kMaxQpWeightRatio (it is the QP's Hessian).
  Eigen::Vector3d qp_weight = Eigen::Vector3d::Ones();
  QpSettings qp;

  /// Every violated rule, as "key: rule" (empty when valid), the keys named as in the YAML
  /// files (vehicle.mass_kg, vehicle.thrust_map.pwm_max, rectifier.qp_weight, ...).
  std::vector<std::string> validate() const;
};

/// The rectifier's view of the vehicle (from the state estimator), world frame ENU.
struct VehicleState {
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d velocity_mps = Eigen::Vector3d::Zero();
  double yaw_rad = 0.0;   ///< ψ of eq. (1), used in eq. (6)/(7).
  double tilt_rad = 0.0;  ///< Measured tilt, for AccelerationMap::thrust_from_measured_tilt.
  /// The state is a coast on the vehicle model through a gap in the poses (StateEstimator), not
  /// a measurement: the disturbance observer does not learn from it.
  bool coasting = false;
  /// How uncertain the position is [m, ≥ 0]: every position barrier is judged as h − this, so the
  /// vehicle keeps that much further inside (0 with fresh poses).
  double barrier_margin_m = 0.0;
};

/// Per-barrier part of a step's result.
struct BarrierStatus {
  double h_m = 0.0;         ///< h(r).
  double h_dot_mps = 0.0;   ///< ḣ = ∇hᵀv.
  double multiplier = 0.0;  ///< QP multiplier of its row (0 when inactive).
  bool engaged = false;     ///< Enforced: h ≥ 0 has been seen since reset().
  bool active = false;      ///< Its row is in the QP's active set.
};

/// Everything one step decided, for the command and the status message.
struct RectifierResult {
  CrazyflieCommand command;  ///< To send (yaw rate copied from the pilot).
  AttitudeThrust pilot;      ///< Pilot's roll, pitch, thrust [N].
  AttitudeThrust rectified;  ///< Command's roll, pitch, and the thrust of its PWM [N].
  Eigen::Vector3d u_mps2 = Eigen::Vector3d::Zero();      ///< Pilot acceleration, eq. (6)/(8).
  Eigen::Vector3d u_hat_mps2 = Eigen::Vector3d::Zero();  ///< Rectified acceleration, eq. (11).
  QpSolution qp;
  int num_qp_rows = 0;
  int num_barriers = 0;
  std::array<BarrierStatus, kMaxBarriers> barriers{};
  bool overridden = false;  ///< The command differs from the pilot's in roll, pitch or thrust.
  /// AttitudeModel::kExact without thrust_from_measured_tilt only: the QP's û needed more than
  /// the largest thrust (its row can bound only t_z); u_hat_mps2 is then what the command
  /// delivers, along the QP's direction. Measured-tilt thrust (the default) never saturates.
  bool thrust_saturated = false;
  bool input_valid = true;  ///< False if the pilot command or the state was not finite.
  /// The rectified pitch or roll exceeded max_tilt_rad and was clamped to it (u_hat_mps2 is then
  /// what the clamped command gives).
  bool tilt_clamped = false;
  /// How far ahead [s] the barriers were judged: kBraking: the horizontal and vertical delays;
  /// kPaperEcbf: attitude_lag_compensation_s (horizontal and vertical position alike).
  double prediction_horizon_xy_s = 0.0;
  double prediction_horizon_z_s = 0.0;
  Eigen::Vector3d predicted_position_m = Eigen::Vector3d::Zero();    ///< Where they were judged.
  Eigen::Vector3d predicted_velocity_mps = Eigen::Vector3d::Zero();  ///< With this velocity.
  Eigen::Vector3d disturbance_mps2 = Eigen::Vector3d::Zero();        ///< d̂ used (kBraking only).
};

/// The supervisory safety rectifier of Fig. 3: pilot command → u (eq. (6)) → ECBF QP (eq. (10),
/// (11), (16)) with input limits → û → command (eq. (7), inverse of eq. (13)).
///
/// Policies:
///  * Pass-through: when no row is active the pilot's command is returned bit for bit.
///  * Engagement: a barrier is enforced from the first step since reset() at which h ≥ 0, so a
///    vehicle that arms outside a constraint (on the floor below the box) flies into the set and
///    is held there from then on; nothing jumps at arming.
///  * Infeasible: the input limits hold and the barrier rows are relaxed by the least uniform
///    violation (solveQpRelaxed), status kRelaxed.
///  * Invalid input (non-finite pilot command or state): input_valid = false, level attitude,
///    zero yaw rate, and the PWM of the hover thrust m·g (clamped); the caller's failsafe decides.
/// No heap allocation, no exceptions, no I/O in step().
class Rectifier {
 public:
  /// Preconditions: params.validate() is empty, barriers from buildBarriers(). With
  /// BarrierModel::kBraking a speed limit "<name>/speed_limit" (curvedWallSpeedLimit) is appended
  /// for every keep-in cylinder while there is room for it (kMaxBarriers); barriers() lists them.
  Rectifier(const RectifierParams& params, std::vector<NamedBarrier> barriers);

  /// Forgets engagement and the QP warm start. Call on arming.
  void reset();

  /// One rectifier step at time t_s [s] (recorded only; the core reads no clock).
  void step(const CrazyflieCommand& pilot, const VehicleState& state, double t_s,
            RectifierResult* result);

  const RectifierParams& params() const { return params_; }
  const std::vector<NamedBarrier>& barriers() const { return barriers_; }

  /// Appends the six input-limit rows (tilt, thrust) at yaw ψ and measured tilt to `problem`.
  void addInputLimitRows(double yaw_rad, double tilt_measured_rad, QpProblem* problem) const;

 private:
  /// kBraking: a_b, k, α per barrier from the limits, and the derived speed limits.
  void setUpBraking();
  /// kBraking: one step of the disturbance observer (BrakingModelParams) at t_s [s].
  void updateDisturbance(const Eigen::Vector3d& velocity_mps, double t_s);

  RectifierParams params_;
  std::vector<NamedBarrier> barriers_;
  std::array<BrakingGains, kMaxBarriers> braking_{};            ///< Per barrier, kBraking only.
  CommandHistory history_;                                      ///< û sent, kBraking only.
  Eigen::Vector3d disturbance_mps2_ = Eigen::Vector3d::Zero();  ///< d̂.
  Eigen::Vector3d observer_velocity_mps_ = Eigen::Vector3d::Zero();
  double observer_t_s_ = 0.0;
  bool observer_started_ = false;
  std::array<bool, kMaxBarriers> engaged_{};
  std::array<int, kQpMaxRows> row_to_barrier_{};
  QpActiveSet warm_;
  bool has_warm_ = false;
  double thrust_min_n_ = 0.0;
  double thrust_max_n_ = 0.0;
  double hover_pwm_ = 0.0;
  Eigen::Vector3d last_u_hat_mps2_ = Eigen::Vector3d::Zero();
  Eigen::Vector2d lagged_accel_xy_mps2_ = Eigen::Vector2d::Zero();  ///< û_xy through the lag.
  bool has_last_step_ = false;
  double last_step_s_ = 0.0;
};

}  // namespace cbf_teleop
