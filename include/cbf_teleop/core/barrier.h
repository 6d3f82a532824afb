// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
#pragma once

#include <Eigen/Core>

#include <cstdint>

namespace cbf_teleop {

/// A position barrier h(r) of the world-frame position r [m]: safe where h ≥ 0, in metres near
/// its zero set (for the half-space, spheres and cylinders the gradient there has unit length;
/// for the super-ellipsoid see below). h never exceeds the Euclidean clearance by more than
/// second-order terms: keep-in spheres/cylinders and the super-ellipsoid never exceed it at all,
/// keep-out spheres/cylinders exceed it by (clearance)²/(2R).
/// All shapes are C² everywhere they are evaluated in flight (see each shape).
enum class BarrierShape : std::uint8_t {
  /// h = n·r − d with a unit normal n into the safe side. Box faces and floor/ceiling (eq. (14)).
  kHalfSpace,
  /// Keep-in: h = (R² − ‖r − c‖²)/(2R); keep-out: h = (‖r − c‖² − R²)/(2R).
  kSphere,
  /// A vertical cylinder of radius R about the axis through c (c_z ignored), ρ the horizontal
  /// distance from the axis. Keep-in: h = (R² − ρ²)/(2R); keep-out: h = (ρ² − R²)/(2R).
  /// eq. (17)'s R_min² ≤ x² + y² ≤ R_max² is a keep-out cylinder R_min and a keep-in R_max.
  kVerticalCylinder,
  /// Keep-out super-ellipsoid about c with semi-axes (a, b, c) and exponents r, n (eq. (19)):
  ///   F(p) = (|p_x/a|^r + |p_y/b|^r)^(n/r) + |p_z/c|^n,  p = r − c,
  ///   h = ℓ·(F^(1/n) − 1),  ℓ = min(a, b, c).
  /// F^(1/n) is homogeneous of degree one, so h grows like a distance (eq. (20)'s raw sum grows
  /// like its fourth power); ℓ makes it metres at the nearest face. r, n ≥ 2. p ↦ F^(1/n) is then
  /// a norm whose unit ball (the obstacle) contains the ball of radius ℓ, so h is 1-Lipschitz:
  /// ‖∇h‖ ≤ 1 everywhere (ℓ/a, ℓ/b, ℓ/c where the zero set crosses the three axes, so 1 at the
  /// ends of the shortest semi-axis), and h ≤ the Euclidean clearance. C² away from the
  /// centre, except for n = 2 < r on the axis through c along z, where ∇²h has no limit (there
  /// the limit along a coordinate direction is returned). Within 1e-9 m of the centre (deep
  /// inside the obstacle) h = −ℓ and the derivatives are zero.
  kSuperEllipsoid,
  /// Not a position barrier: a horizontal speed limit, relative degree one,
  ///   h = (v_max² − ‖v_xy‖²)/(2·v_max)  [m/s],
  /// enforced as the first-order CBF ḣ + α·h ≥ 0 (speedLimitRow), not by eq. (10). It makes the
  /// other barriers respect the tilt budget where they cannot do it themselves: in the tube the
  /// radial barriers do not limit tangential speed, and the centripetal demand v²/R grows until
  /// the tilt limit cannot meet it (DESIGN.md). evaluateBarrier() returns zeros for it.
  kHorizontalSpeed,
};

/// One scalar barrier: its shape and parameters. Build with the factory functions.
struct Barrier {
  BarrierShape shape = BarrierShape::kHalfSpace;
  bool keep_out = false;                                  ///< kSphere, kVerticalCylinder.
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();      ///< kHalfSpace, unit length.
  double offset_m = 0.0;                                  ///< kHalfSpace: d.
  Eigen::Vector3d center_m = Eigen::Vector3d::Zero();     ///< Sphere, cylinder, super-ellipsoid.
  double radius_m = 0.0;                                  ///< kSphere, kVerticalCylinder.
  Eigen::Vector3d semi_axes_m = Eigen::Vector3d::Ones();  ///< kSuperEllipsoid (a, b, c).
  double exponent_r = 4.0;                                ///< kSuperEllipsoid.
  double exponent_n = 4.0;                                ///< kSuperEllipsoid.
  double max_speed_mps = 0.0;                             ///< kHorizontalSpeed: v_max.
  double rate_per_s = 0.0;                                ///< kHorizontalSpeed: α.

  /// Safe where normal·r ≥ offset_m. `normal` and `offset_m` are both divided by ‖normal‖ here;
  /// precondition: non-zero (a zero normal is stored as zero, giving the constant h = −offset_m).
  static Barrier halfSpace(const Eigen::Vector3d& normal, double offset_m);
  /// Keep-in (safe inside) or keep-out sphere. Precondition: radius_m > 0.
  static Barrier sphere(const Eigen::Vector3d& center_m, double radius_m, bool keep_out);
  /// Keep-in or keep-out vertical cylinder (center_m.z() is ignored). Precondition: radius_m > 0.
  static Barrier verticalCylinder(const Eigen::Vector3d& center_m, double radius_m, bool keep_out);
  /// A keep-out super-ellipsoid whose zero set has the given semi-axes (already including any
  /// clearance: see ConstraintSet for how d_s is applied). Preconditions: semi-axes > 0,
  /// exponents ≥ 2.
  static Barrier superEllipsoid(const Eigen::Vector3d& center_m, const Eigen::Vector3d& semi_axes_m,
                                double exponent_r, double exponent_n);
  /// Horizontal speed at most max_speed_mps [m/s], approached at rate_per_s [1/s]. Preconditions:
  /// both > 0.
  static Barrier horizontalSpeedLimit(double max_speed_mps, double rate_per_s);
};

/// h, ∇h [1] and ∇²h [1/m] of a barrier at one position.
struct BarrierValue {
  double h = 0.0;
  Eigen::Vector3d gradient = Eigen::Vector3d::Zero();
  Eigen::Matrix3d hessian = Eigen::Matrix3d::Zero();
};

/// Evaluates h, ∇h and ∇²h at position_m [m, world]. No allocation; finite for finite input and
/// parameters that meet the factories' preconditions. ∇²h is symmetric.
BarrierValue evaluateBarrier(const Barrier& barrier, const Eigen::Vector3d& position_m);

/// ECBF gains K = [k₀, k₁] of eq. (10): ḧ + k₁ḣ + k₀h ≥ 0.
struct EcbfGains {
  double k0_per_s2 = 0.0;
  double k1_per_s = 0.0;
};

/// Pole placement for eq. (10): the closed loop ḧ + k₁ḣ + k₀h = 0 has its poles at −p₁ and −p₂
/// (both on the negative real line, as eq. (10) asks): k₁ = p₁ + p₂, k₀ = p₁·p₂.
/// Precondition: p₁, p₂ > 0 [1/s].
EcbfGains gainsFromPoles(double p1_per_s, double p2_per_s);

/// One row of A·û ≤ b (eq. (16)) from eq. (10) for the double integrator (9):
/// ḣ = ∇hᵀv, ḧ = vᵀ∇²h·v + ∇hᵀû, so ḧ + k₁ḣ + k₀h ≥ 0 ⇔ (−∇h)ᵀû ≤ vᵀ∇²h·v + k₁ḣ + k₀h.
struct EcbfRow {
  Eigen::Vector3d a = Eigen::Vector3d::Zero();  ///< −∇h.
  double b = 0.0;                               ///< [m/s²].
  double h = 0.0;                               ///< [m].
  double h_dot = 0.0;                           ///< [m/s].
};

/// The row of a kHorizontalSpeed barrier at velocity_mps [m/s]: ḣ = −v_xyᵀû_xy / v_max, so
/// ḣ + α·h ≥ 0 ⇔ (v_x, v_y, 0)ᵀû / v_max ≤ α·h. h is in m/s here; h_dot is reported as 0 (it
/// depends on û).
EcbfRow speedLimitRow(const Barrier& barrier, const Eigen::Vector3d& velocity_mps);

/// The ECBF row of a barrier value at world-frame velocity velocity_mps [m/s].
EcbfRow ecbfRow(const BarrierValue& value, const Eigen::Vector3d& velocity_mps,
                const EcbfGains& gains);

/// Gains of the braking barrier (the ArduPilot AC_Avoid braking curve made a first-order CBF).
/// For a position barrier h with gradient ∇h the approach speed is v_n = −∇hᵀv, and the braking
/// curve is the approach speed from which a constant deceleration a_b stops at the zero set,
///   v_max(h) = √(2·a_b·h + v₀²) − v₀  (h ≥ 0),   v_max(h) = k·h  (h < 0),   v₀ = a_b/k,
/// (the offset v₀ makes it C¹ with slope k at h = 0, so outside the set it asks for a return at
/// speed k·|h| instead of dividing by zero). The barrier ψ = v_max(h) − v_n ≥ 0 has relative
/// degree one in û everywhere: with ḣ = −v_n and v̇_n = −(∇hᵀû + vᵀ∇²h·v),
///   ψ̇ + α·ψ ≥ 0  ⇔  (−∇h)ᵀû ≤ vᵀ∇²h·v − v_max'(h)·v_n + α·ψ.
/// On the curve (ψ = 0, h ≥ 0) the braking it asks for along ∇h is v_max'·v_max − vᵀ∇²h·v =
/// a_b·v_max/(v_max + v₀) − vᵀ∇²h·v < a_b − vᵀ∇²h·v: never more than a_b on a flat wall, so with
/// a_b a fraction of what the tilt (or thrust) limit gives the QP's answer is reachable.
struct BrakingGains {
  double braking_mps2 = 0.0;     ///< a_b [m/s²], > 0.
  double wall_gain_per_s = 0.0;  ///< k = v_max'(0) [1/s], > 0.
  double rate_per_s = 0.0;       ///< α [1/s], > 0.
};

/// v_max(h) [m/s] of BrakingGains at h_m [m]; *slope_per_s (if not null) gets v_max'(h) [1/s].
/// Precondition: gains > 0.
double brakingSpeed(const BrakingGains& gains, double h_m, double* slope_per_s);

/// The h [m] at which the braking curve of `gains` allows approach_mps [m/s] (≥ 0): the inverse
/// of brakingSpeed() on h ≥ 0, ((v + v₀)² − v₀²)/(2·a_b).
double brakingHeight(const BrakingGains& gains, double approach_mps);

/// The braking barrier's row (see BrakingGains) at world-frame velocity velocity_mps [m/s]:
/// a = −∇h, b [m/s²] as above; h is the position barrier's h [m], h_dot = ∇hᵀv [m/s].
EcbfRow brakingRow(const BarrierValue& value, const Eigen::Vector3d& velocity_mps,
                   const BrakingGains& gains);

/// The braking barrier's row for a vehicle whose acceleration a follows the commanded û through
/// a first-order lag τ ≥ 0, τ·ȧ = û − a (the attitude loop after its dead time): ψ of
/// BrakingGains has relative degree two in û, and the row enforces the first-order condition on
/// its linear τ-ahead value ψ_τ = ψ + τ·ψ̇ (a high-order CBF whose inner gain is 1/τ):
///   ψ̇_τ + α·ψ_τ ≥ 0,  ψ̇ = −v_max'·v_n − a_n,  a_n = v̇_n = −∇hᵀa − vᵀ∇²h·v,
///   ψ̈ = v_max''·v_n² − v_max'·a_n − (u_n − a_n)/τ,  u_n = −∇hᵀû − vᵀ∇²h·v
///   ⇔ (−∇h)ᵀû ≤ vᵀ∇²h·v − v_max'·v_n + τ·(v_max''·v_n² − v_max'·a_n) + α·(ψ + τ·ψ̇)
/// (the curvature's own rate of change is left out). ψ_τ ≥ 0 keeps ψ ≥ 0 (ψ̇ ≥ −ψ/τ), and for
/// τ = 0 this is brakingRow(). Position, velocity and acceleration world frame [m, m/s, m/s²].
EcbfRow brakingLagRow(const BarrierValue& value, const Eigen::Vector3d& velocity_mps,
                      const Eigen::Vector3d& acceleration_mps2, const BrakingGains& gains,
                      double lag_s);

/// The speed limit's row (speedLimitRow()) for the same lag: the first-order condition on
/// ψ_τ = h + τ·ḣ (h in m/s, ḣ = −v_xyᵀa_xy/v_max) with ḧ taken as −v_xyᵀȧ_xy/v_max,
///   (v_x, v_y, 0)ᵀû / v_max ≤ α·(h − τ·v_xyᵀa_xy/v_max).
/// The term ‖a_xy‖²/v_max of the speed's second derivative is left out: it is what a turn at
/// constant speed has (there v_xyᵀȧ_xy = −‖a_xy‖² cancels it), and keeping it would forbid
/// every hard turn near the limit.
EcbfRow speedLimitLagRow(const Barrier& barrier, const Eigen::Vector3d& velocity_mps,
                         const Eigen::Vector3d& acceleration_mps2, double lag_s);

/// The horizontal speed [m/s] at which a wall of radius R curving round the vehicle (a keep-in
/// cylinder or sphere, vᵀ∇²h·v = −v²/R) takes, on the braking curve, the whole acceleration
/// budget a_max [m/s²] that braking at a_b [m/s²] leaves: a_b + v²/R ≤ a_max ⇔
/// v ≤ √((a_max − a_b)·R). Precondition: a_max > a_b > 0, R > 0.
double curvedWallSpeedLimit(double max_accel_mps2, double braking_mps2, double radius_m);

}  // namespace cbf_teleop
