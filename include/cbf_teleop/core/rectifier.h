// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
#pragma once

#include <Eigen/Core>

#include <array>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include <memory>

#include "cbf_teleop/core/attitude_map.h"
#include "cbf_teleop/core/barrier_model/barrier_model.h"
#include "cbf_teleop/core/barrier_model/braking.h"
#include "cbf_teleop/core/barrier_model/robust_braking.h"
#include "cbf_teleop/core/command.h"
#include "cbf_teleop/core/constraint_set.h"
#include "cbf_teleop/core/qp.h"
#include "cbf_teleop/core/thrust_map.h"
#include "cbf_teleop/core/vehicle_state.h"

namespace cbf_teleop {

/// Bound on rectifier.qp_weight: each entry within [1/this, this] and max/min ≤ this, so the
/// QP's Hessian has a condition number the solver's tolerances are meaningful for.
constexpr double kMaxQpWeightRatio = 1e3;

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
  BarrierModelKind barrier_model = BarrierModelKind::kPaperEcbf;
  /// Used (and validated) with BarrierModelKind::kBraking and kRobustBraking only.
  BrakingModelParams braking;
  RobustBrakingParams robust;  ///< Used (and validated) with kRobustBraking only.
  /// BarrierModelKind::kPaperEcbf: τ [s] of the onboard attitude loop, in [0, 0.5]. The
  /// barriers are evaluated τ ahead (PaperEcbfModel). 0 = the paper's instantaneous double
  /// integrator.
  double attitude_lag_compensation_s = 0.0;
  /// Diagonal weight of ‖û − u‖² (eq. (11)): entries in [1/kMaxQpWeightRatio,
  /// kMaxQpWeightRatio], max/min ≤ kMaxQpWeightRatio (it is the QP's Hessian).
  Eigen::Vector3d qp_weight = Eigen::Vector3d::Ones();
  QpSettings qp;

  /// Every violated rule, as "key: rule" (empty when valid), the keys named as in the YAML
  /// files (vehicle.mass_kg, vehicle.thrust_map.pwm_max, rectifier.qp_weight, ...).
  std::vector<std::string> validate() const;
};

/// What a caller may tighten for one step (the supervisor while it coasts through a gap in the
/// poses) besides the estimate's own VehicleState::barrier_margin_m. The default tightens
/// nothing.
struct StepLimits {
  /// A roll and pitch limit below RectifierParams::max_tilt_rad [rad], > 0 (+∞: none).
  double max_tilt_rad = std::numeric_limits<double>::infinity();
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
  /// How far ahead [s] the barriers were judged (BarrierPrediction), where, at what velocity, and
  /// the bias d̂ the model added to û (zero for the paper's ECBF). Zero on an invalid step.
  double prediction_horizon_xy_s = 0.0;
  double prediction_horizon_z_s = 0.0;
  Eigen::Vector3d predicted_position_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d predicted_velocity_mps = Eigen::Vector3d::Zero();
  Eigen::Vector3d disturbance_mps2 = Eigen::Vector3d::Zero();
  /// The PWM that holds the vehicle level and still as the model believes it now (with d̂ and
  /// the thrust scale): what a failsafe that has lost the poses should hover with [PWM].
  double hover_thrust_pwm = 0.0;
  /// The model's thrust scale (BarrierPrediction::thrust_scale; 1 for paper_ecbf and braking):
  /// thrust_n fields are the configured map's thrust times it.
  double thrust_scale = 1.0;
  /// The heading [rad] û was mapped with (BarrierPrediction::yaw_rad).
  double mapped_yaw_rad = 0.0;
  /// The pilot's yaw rate was capped near a wall (command.yaw_rate_radps is the capped one).
  bool yaw_rate_capped = false;
  StepLimits limits;              ///< What the caller tightened at this step.
  double barrier_margin_m = 0.0;  ///< The margin the barriers were judged with [m].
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
/// Every field of the result is written at every step (one exit), so none is left from an
/// earlier one. No heap allocation, no exceptions, no I/O in step().
class Rectifier {
 public:
  /// Preconditions: params.validate() is empty, barriers from buildBarriers(). The barrier model
  /// may append barriers it derives (BrakingModel: a speed limit per keep-in cylinder);
  /// barriers() lists them all. Start-up only: allocates.
  Rectifier(const RectifierParams& params, std::vector<NamedBarrier> barriers);

  /// Forgets engagement, the QP warm start and what the barrier model learned. Call on arming.
  void reset();

  /// One rectifier step at time t_s [s] (the model's time; the core reads no clock), with the
  /// caller's `limits` (a tilt cap; one that is not positive counts as none). Every position
  /// barrier is judged as h − state.barrier_margin_m (a margin that is not finite and positive
  /// counts as none).
  void step(const CrazyflieCommand& pilot, const VehicleState& state, double t_s,
            RectifierResult* result, const StepLimits& limits = StepLimits());

  const RectifierParams& params() const { return params_; }
  const std::vector<NamedBarrier>& barriers() const { return barriers_; }

  /// Appends the six input-limit rows (tilt up to max_tilt_rad, thrust) at yaw ψ and measured
  /// tilt to `problem`, the thrust range times thrust_scale (> 0).
  void addInputLimitRows(double yaw_rad, double tilt_measured_rad, double max_tilt_rad,
                         double thrust_scale, QpProblem* problem) const;

 private:
  // The phases of step(), in order.
  /// The invalid-input answer: level, zero yaw rate, hover PWM.
  void holdLevel(RectifierResult* r) const;
  /// The barrier rows of the model's prediction into `problem` (after the input limits), with
  /// engagement and each barrier's status.
  void addBarrierRows(const VehicleState& state, double margin_m, QpProblem* problem,
                      RectifierResult* r);
  /// Solves, keeps the warm start, marks the active barriers.
  void solve(const QpProblem& problem, RectifierResult* r);
  /// û → roll, pitch, thrust at the model's yaw (the pilot's own command when nothing binds).
  void toCommand(const CrazyflieCommand& pilot, const VehicleState& state,
                 const BarrierPrediction& prediction, double max_tilt_rad,
                 RectifierResult* r) const;

  RectifierParams params_;
  std::vector<NamedBarrier> barriers_;
  std::unique_ptr<BarrierModel> model_;
  std::array<bool, kMaxBarriers> engaged_{};
  std::array<int, kQpMaxRows> row_to_barrier_{};
  QpActiveSet warm_;
  bool has_warm_ = false;
  double thrust_min_n_ = 0.0;
  double thrust_max_n_ = 0.0;
  double hover_pwm_ = 0.0;
};

}  // namespace cbf_teleop
