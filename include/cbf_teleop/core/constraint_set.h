// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
#pragma once

#include <Eigen/Core>

#include <string>
#include <variant>
#include <vector>

#include "cbf_teleop/core/barrier.h"
#include "cbf_teleop/core/qp.h"

namespace cbf_teleop {

/// Input-limit rows the rectifier always adds to the QP (tilt: 4, thrust: 2).
constexpr int kInputLimitRows = 6;
/// Most scalar barriers one rectifier can enforce: the QP rows left after the input limits.
constexpr int kMaxBarriers = kQpMaxRows - kInputLimitRows;

/// Largest |coordinate| or size of a constraint [m]: a flight room (a mocap hall is < 100 m).
/// Beyond it a "constraint" constrains nothing, and ±1e308 corners overflow max − min.
constexpr double kMaxRoomExtent_m = 100.0;
/// Largest speed a speed_limit constraint may allow [m/s]: faster than any indoor quadrotor.
constexpr double kMaxSpeedLimit_mps = 20.0;
/// Largest pole·step product: the ECBF condition (10) is enforced only at the control steps,
/// with the command held in between, so a pole p must stay slow against the step Δt; with
/// p·Δt ≤ 0.2 the barrier moves by at most ~20 % of its decay per step (e^{-0.2} = 0.82).
constexpr double kMaxPoleTimesStep = 0.2;
/// Largest pole any configuration may use [1/s]: kMaxPoleTimesStep at 1000 Hz, the fastest
/// node.rate_hz. checkPolesForRate() applies the node's own rate.
constexpr double kMaxPole_per_s = 200.0;

/// ECBF poles [1/s] for eq. (10): the closed loop ḧ + k₁ḣ + k₀h = 0 has poles −p1, −p2.
struct PolePair {
  double p1_per_s = 0.0;
  double p2_per_s = 0.0;
};

/// Poles by barrier direction. Horizontal barriers must stay slow relative to the attitude lag
/// (p·τ ≲ 0.2–0.3); floor and ceiling need fast poles (a constant vertical model error d settles
/// at h = −d/k₀). See DESIGN.md, "Where the paper's method, as written, is not safe".
struct PoleConfig {
  PolePair horizontal;  ///< Walls, the tube, spheres, super-ellipsoids, tilted half-spaces.
  PolePair vertical;    ///< Half-spaces whose normal is within 45° of ±z (floor, ceiling).
};

/// The virtual box of eq. (14): min_m ≤ r ≤ max_m, as six half-spaces (eq. (15)/(16)).
struct BoxSpec {
  std::string name;
  Eigen::Vector3d min_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d max_m = Eigen::Vector3d::Zero();
};

/// The virtual tube of eq. (17): an annulus R_min ≤ ρ ≤ R_max about a vertical axis through
/// center_xy_m, between z_min_m and z_max_m. Four barriers: inner (keep-out cylinder), outer
/// (keep-in cylinder), floor, ceiling.
struct TubeSpec {
  std::string name;
  Eigen::Vector2d center_xy_m = Eigen::Vector2d::Zero();
  double inner_radius_m = 0.0;
  double outer_radius_m = 0.0;
  double z_min_m = 0.0;
  double z_max_m = 0.0;
};

/// A physical obstacle (eq. (19)/(20)): a super-ellipsoid about center_m with semi-axes
/// half_extents_m (the obstacle's half sizes) and exponents r, n. The barrier keeps a true
/// clearance of clearance_m (d_s) at the faces: its zero set is the super-ellipsoid with semi-axes
/// half_extents_m + clearance_m (see Barrier::superEllipsoid).
struct SuperEllipsoidSpec {
  std::string name;
  Eigen::Vector3d center_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d half_extents_m = Eigen::Vector3d::Zero();
  double exponent_r = 4.0;
  double exponent_n = 4.0;
  double clearance_m = 0.0;
};

/// A half-space: safe where normal·r ≥ offset_m.
struct HalfSpaceSpec {
  std::string name;
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();
  double offset_m = 0.0;
};

/// A sphere to stay inside (keep_out = false) or outside of (keep_out = true).
struct SphereSpec {
  std::string name;
  Eigen::Vector3d center_m = Eigen::Vector3d::Zero();
  double radius_m = 0.0;
  bool keep_out = true;
};

/// A limit on the horizontal speed (BarrierShape::kHorizontalSpeed): what keeps the tube's
/// barriers within the tilt budget. With v ≤ v_max the centripetal demand at the outer wall is
/// v_max²/R_max; choose v_max so that stays well below g·tan(max tilt) (1.2 m/s at 0.8 m needs
/// 1.8 m/s² of the 5.7 m/s² that 30° gives).
struct SpeedLimitSpec {
  std::string name;
  double max_horizontal_speed_mps = 0.0;
  double rate_per_s = 0.0;  ///< α of ḣ + α·h ≥ 0.
};

/// One entry of a scenario's constraint list.
using ConstraintSpec =
    std::variant<BoxSpec, TubeSpec, SuperEllipsoidSpec, HalfSpaceSpec, SphereSpec, SpeedLimitSpec>;

/// Every rule the spec breaks, as "<name>.<field>: rule" (empty when valid): finite numbers,
/// min < max, 0 < R_min < R_max, positive half extents, exponents ≥ 2, clearance ≥ 0, non-zero
/// normal, positive radius, positive speed and rate, a non-empty name; every coordinate, size
/// and offset within ±kMaxRoomExtent_m, speeds ≤ kMaxSpeedLimit_mps, rates ≤ kMaxPole_per_s.
std::vector<std::string> validate(const ConstraintSpec& spec);

/// A scalar barrier with its name ("box/x_max", "tube/outer", …) and gains, ready for the QP.
struct NamedBarrier {
  std::string name;
  Barrier barrier;
  EcbfGains gains;
  bool vertical = false;  ///< Which PoleConfig entry its gains came from.
};

/// Expands specs into scalar barriers with gains from `poles`. Returns every error of every spec
/// (and of the poles: finite, > 0 and ≤ kMaxPole_per_s; and the total count ≤ kMaxBarriers,
/// names unique); `out`
/// is filled only when there is none. Start-up only: allocates.
std::vector<std::string> buildBarriers(const std::vector<ConstraintSpec>& specs,
                                       const PoleConfig& poles, std::vector<NamedBarrier>* out);

/// Height [m] of the lowest floor among `barriers`: min of d/n_z over the half-spaces n·r ≥ d
/// whose unit normal is within 45° of +z (for a tilted floor, its height above the world
/// origin); +∞ when there is none. The supervisor's landed_height_m must be below it, or the
/// joystick-lost landing would disarm in the air.
double lowestFloor_m(const std::vector<NamedBarrier>& barriers);

/// The poles' bound for a node stepping at rate_hz [Hz]: every pole ≤ kMaxPoleTimesStep ·
/// rate_hz. Returns "poles.<direction>_per_s: rule" for each pair that breaks it.
std::vector<std::string> checkPolesForRate(const PoleConfig& poles, double rate_hz);

}  // namespace cbf_teleop
