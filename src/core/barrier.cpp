// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
#include "cbf_teleop/core/barrier.h"

#include <algorithm>
#include <cmath>

namespace cbf_teleop {
namespace {

constexpr double kCenterGuard_m = 1e-9;

double signOf(double x) { return x > 0.0 ? 1.0 : (x < 0.0 ? -1.0 : 0.0); }

BarrierValue evaluateHalfSpace(const Barrier& b, const Eigen::Vector3d& r) {
  BarrierValue v;
  v.h = b.normal.dot(r) - b.offset_m;
  v.gradient = b.normal;
  return v;
}

BarrierValue evaluateSphere(const Barrier& b, const Eigen::Vector3d& r) {
  const double sign = b.keep_out ? 1.0 : -1.0;
  const double radius = b.radius_m;
  const Eigen::Vector3d p = r - b.center_m;
  BarrierValue v;
  // (‖p‖² − R²)/(2R) = (‖p‖ − R)(‖p‖ + R)/(2R); the product form keeps h accurate near the
  // surface, where the difference of squares cancels.
  const double dist = p.norm();
  v.h = sign * (dist - radius) * (dist + radius) / (2.0 * radius);
  v.gradient = sign * p / radius;
  v.hessian = (sign / radius) * Eigen::Matrix3d::Identity();
  return v;
}

BarrierValue evaluateCylinder(const Barrier& b, const Eigen::Vector3d& r) {
  const double sign = b.keep_out ? 1.0 : -1.0;
  const double radius = b.radius_m;
  const double px = r.x() - b.center_m.x();
  const double py = r.y() - b.center_m.y();
  const double rho = std::hypot(px, py);
  BarrierValue v;
  v.h = sign * (rho - radius) * (rho + radius) / (2.0 * radius);
  v.gradient << sign * px / radius, sign * py / radius, 0.0;
  v.hessian(0, 0) = sign / radius;
  v.hessian(1, 1) = sign / radius;
  return v;
}

// S(s) = F(s)^(1/n) with F = (|u|^r + |v|^r)^(n/r) + |w|^n in the scaled coordinates
// s = (u, v, w) = D⁻¹p, D = diag(a, b, c). S is homogeneous of degree one, so
//   S(s) = m·S(s/m),  ∇S(s) = ∇S(s/m),  ∇²S(s) = ∇²S(s/m)/m
// with m = max|s_i|: after the scaling F ∈ [1, 3], so nothing overflows and F, S, their
// derivatives keep full precision (powers of the small components may underflow harmlessly).
//
// The xy part G^(n/r), G = |u|^r + |v|^r, has the derivatives (q = n/r)
//   ∂/∂u       = n·G^(q−1)·sgn(u)|u|^(r−1)
//   ∂²/∂u²     = n(n−r)·G^(q−2)|u|^(2r−2) + n(r−1)·G^(q−1)|u|^(r−2)
//   ∂²/∂u∂v    = n(n−r)·G^(q−2)·sgn(u)|u|^(r−1)·sgn(v)|v|^(r−1).
// With the shares t_u = |u|^r/G, t_v = |v|^r/G ∈ [0, 1] every power of G that appears is
// G^((n−1)/r) or G^((n−2)/r), both bounded for n ≥ 2, instead of 0·∞ near the z axis:
//   ∂/∂u    = n·sgn(u)·t_u^(1−1/r)·G^((n−1)/r)
//   ∂²/∂u²  = n·G^((n−2)/r)·[(n−r)·t_u^(2−2/r) + (r−1)·t_u^(1−2/r)]
//   ∂²/∂u∂v = n(n−r)·sgn(u)sgn(v)·(t_u·t_v)^(1−1/r)·G^((n−2)/r).
// On the axis itself (G = 0) the xy block is the limit along a coordinate axis, n(n−1)·0^(n−2)·I:
// zero for n > 2, 2·I for n = 2 (exact for r = 2; for n = 2 < r the Hessian has no limit there).
BarrierValue evaluateSuperEllipsoid(const Barrier& b, const Eigen::Vector3d& r) {
  const Eigen::Vector3d p = r - b.center_m;
  const Eigen::Vector3d& axes = b.semi_axes_m;
  const double ell = axes.minCoeff();
  BarrierValue out;
  if (p.norm() <= kCenterGuard_m) {
    out.h = -ell;
    return out;
  }
  const double er = b.exponent_r;
  const double en = b.exponent_n;
  const Eigen::Vector3d s_raw = p.cwiseQuotient(axes);
  const double m = s_raw.cwiseAbs().maxCoeff();
  const Eigen::Vector3d s = s_raw / m;

  const double au = std::fabs(s.x()), av = std::fabs(s.y()), aw = std::fabs(s.z());
  const double pu = std::pow(au, er), pv = std::pow(av, er);
  const double g = pu + pv;

  Eigen::Vector3d grad_f = Eigen::Vector3d::Zero();
  Eigen::Matrix3d hess_f = Eigen::Matrix3d::Zero();
  double f = std::pow(aw, en);
  if (g > 0.0) {
    const double tu = pu / g, tv = pv / g;
    const double g1 = std::pow(g, (en - 1.0) / er);
    const double g2 = std::pow(g, (en - 2.0) / er);
    f += std::pow(g, en / er);
    grad_f.x() = en * signOf(s.x()) * std::pow(tu, 1.0 - 1.0 / er) * g1;
    grad_f.y() = en * signOf(s.y()) * std::pow(tv, 1.0 - 1.0 / er) * g1;
    hess_f(0, 0) =
        en * g2 *
        ((en - er) * std::pow(tu, 2.0 - 2.0 / er) + (er - 1.0) * std::pow(tu, 1.0 - 2.0 / er));
    hess_f(1, 1) =
        en * g2 *
        ((en - er) * std::pow(tv, 2.0 - 2.0 / er) + (er - 1.0) * std::pow(tv, 1.0 - 2.0 / er));
    hess_f(0, 1) =
        en * (en - er) * signOf(s.x()) * signOf(s.y()) * std::pow(tu * tv, 1.0 - 1.0 / er) * g2;
    hess_f(1, 0) = hess_f(0, 1);
  } else {
    const double axis_curvature = en == 2.0 ? 2.0 : 0.0;
    hess_f(0, 0) = axis_curvature;
    hess_f(1, 1) = axis_curvature;
  }
  // |w|^n: derivative n·sgn(w)|w|^(n−1), second derivative n(n−1)|w|^(n−2) (pow(0, 0) = 1).
  grad_f.z() = en * signOf(s.z()) * std::pow(aw, en - 1.0);
  hess_f(2, 2) = en * (en - 1.0) * std::pow(aw, en - 2.0);

  // S = F^(1/n): ∇S = F^(1/n−1)/n·∇F, ∇²S = F^(1/n−1)/n·∇²F + (1/n)(1/n−1)F^(1/n−2)·∇F∇Fᵀ.
  const double inv_n = 1.0 / en;
  const double s_scaled = std::pow(f, inv_n);
  const double d1 = inv_n * s_scaled / f;
  const double d2 = inv_n * (inv_n - 1.0) * s_scaled / (f * f);
  const Eigen::Vector3d grad_s = d1 * grad_f;

  // Back to p = D·s: ∇_p = D⁻¹∇_s, ∇²_p = D⁻¹∇²_s D⁻¹; then h = ℓ(S − 1). The Hessian is built
  // entry by entry from commutative products (g_i·g_j, (1/d_i)(1/d_j)) so it is exactly
  // symmetric; matrix expressions would round (i, j) and (j, i) differently.
  const Eigen::Vector3d inv_axes = axes.cwiseInverse();
  out.h = ell * (m * s_scaled - 1.0);
  out.gradient = ell * grad_s.cwiseProduct(inv_axes);
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      const double hess_s = (d1 * hess_f(i, j) + d2 * (grad_f(i) * grad_f(j))) / m;
      out.hessian(i, j) = ell * hess_s * (inv_axes(i) * inv_axes(j));
    }
  }
  return out;
}

}  // namespace

Barrier Barrier::halfSpace(const Eigen::Vector3d& normal, double offset_m) {
  Barrier b;
  b.shape = BarrierShape::kHalfSpace;
  const double norm = normal.norm();
  b.normal = norm > 0.0 ? Eigen::Vector3d(normal / norm) : Eigen::Vector3d::Zero();
  // n·r ≥ d is the same set as (n/‖n‖)·r ≥ d/‖n‖.
  b.offset_m = norm > 0.0 ? offset_m / norm : offset_m;
  return b;
}

Barrier Barrier::sphere(const Eigen::Vector3d& center_m, double radius_m, bool keep_out) {
  Barrier b;
  b.shape = BarrierShape::kSphere;
  b.center_m = center_m;
  b.radius_m = radius_m;
  b.keep_out = keep_out;
  return b;
}

Barrier Barrier::verticalCylinder(const Eigen::Vector3d& center_m, double radius_m, bool keep_out) {
  Barrier b;
  b.shape = BarrierShape::kVerticalCylinder;
  b.center_m = center_m;
  b.radius_m = radius_m;
  b.keep_out = keep_out;
  return b;
}

Barrier Barrier::superEllipsoid(const Eigen::Vector3d& center_m, const Eigen::Vector3d& semi_axes_m,
                                double exponent_r, double exponent_n) {
  Barrier b;
  b.shape = BarrierShape::kSuperEllipsoid;
  b.keep_out = true;
  b.center_m = center_m;
  b.semi_axes_m = semi_axes_m;
  b.exponent_r = exponent_r;
  b.exponent_n = exponent_n;
  return b;
}

BarrierValue evaluateBarrier(const Barrier& barrier, const Eigen::Vector3d& position_m) {
  switch (barrier.shape) {
    case BarrierShape::kHalfSpace:
      return evaluateHalfSpace(barrier, position_m);
    case BarrierShape::kSphere:
      return evaluateSphere(barrier, position_m);
    case BarrierShape::kVerticalCylinder:
      return evaluateCylinder(barrier, position_m);
    case BarrierShape::kSuperEllipsoid:
      return evaluateSuperEllipsoid(barrier, position_m);
    case BarrierShape::kHorizontalSpeed:
      break;  // not a position barrier: see speedLimitRow()
  }
  return BarrierValue{};
}

EcbfGains gainsFromPoles(double p1_per_s, double p2_per_s) {
  EcbfGains gains;
  gains.k1_per_s = p1_per_s + p2_per_s;
  gains.k0_per_s2 = p1_per_s * p2_per_s;
  return gains;
}

EcbfRow ecbfRow(const BarrierValue& value, const Eigen::Vector3d& velocity_mps,
                const EcbfGains& gains) {
  EcbfRow row;
  row.a = -value.gradient;
  row.h = value.h;
  row.h_dot = value.gradient.dot(velocity_mps);
  row.b = velocity_mps.dot(value.hessian * velocity_mps) + gains.k1_per_s * row.h_dot +
          gains.k0_per_s2 * row.h;
  return row;
}

Barrier Barrier::horizontalSpeedLimit(double max_speed_mps, double rate_per_s) {
  Barrier b;
  b.shape = BarrierShape::kHorizontalSpeed;
  b.max_speed_mps = max_speed_mps;
  b.rate_per_s = rate_per_s;
  return b;
}

EcbfRow speedLimitRow(const Barrier& barrier, const Eigen::Vector3d& velocity_mps) {
  const double v_max = barrier.max_speed_mps;
  const Eigen::Vector3d v_xy(velocity_mps.x(), velocity_mps.y(), 0.0);
  EcbfRow row;
  row.h = (v_max * v_max - v_xy.squaredNorm()) / (2.0 * v_max);
  row.a = v_xy / v_max;
  row.b = barrier.rate_per_s * row.h;
  return row;
}

double brakingSpeed(const BrakingGains& gains, double h_m, double* slope_per_s) {
  const double k = gains.wall_gain_per_s;
  const double v0 = gains.braking_mps2 / k;
  double speed = k * h_m;
  double slope = k;
  if (h_m > 0.0) {
    const double root = std::sqrt(2.0 * gains.braking_mps2 * h_m + v0 * v0);
    speed = root - v0;
    slope = gains.braking_mps2 / root;
  }
  if (slope_per_s != nullptr) *slope_per_s = slope;
  return speed;
}

double brakingHeight(const BrakingGains& gains, double approach_mps) {
  const double v0 = gains.braking_mps2 / gains.wall_gain_per_s;
  const double v = approach_mps + v0;
  return (v * v - v0 * v0) / (2.0 * gains.braking_mps2);
}

EcbfRow brakingRow(const BarrierValue& value, const Eigen::Vector3d& velocity_mps,
                   const BrakingGains& gains) {
  double slope = 0.0;
  const double v_max = brakingSpeed(gains, value.h, &slope);
  EcbfRow row;
  row.a = -value.gradient;
  row.h = value.h;
  row.h_dot = value.gradient.dot(velocity_mps);
  const double v_n = -row.h_dot;
  row.b = velocity_mps.dot(value.hessian * velocity_mps) - slope * v_n +
          gains.rate_per_s * (v_max - v_n);
  return row;
}

EcbfRow brakingLagRow(const BarrierValue& value, const Eigen::Vector3d& velocity_mps,
                      const Eigen::Vector3d& acceleration_mps2, const BrakingGains& gains,
                      double lag_s) {
  double slope = 0.0;
  const double v_max = brakingSpeed(gains, value.h, &slope);
  // v_max'' = −v_max'³/a_b on the square-root branch, 0 on the linear one.
  const double curvature = value.h > 0.0 ? -slope * slope * slope / gains.braking_mps2 : 0.0;
  EcbfRow row;
  row.a = -value.gradient;
  row.h = value.h;
  row.h_dot = value.gradient.dot(velocity_mps);
  const double v_n = -row.h_dot;
  const double centripetal = velocity_mps.dot(value.hessian * velocity_mps);
  const double a_n = -value.gradient.dot(acceleration_mps2) - centripetal;
  const double psi = v_max - v_n;
  const double psi_dot = -slope * v_n - a_n;
  row.b = centripetal - slope * v_n + lag_s * (curvature * v_n * v_n - slope * a_n) +
          gains.rate_per_s * (psi + lag_s * psi_dot);
  return row;
}

EcbfRow speedLimitLagRow(const Barrier& barrier, const Eigen::Vector3d& velocity_mps,
                         const Eigen::Vector3d& acceleration_mps2, double lag_s) {
  EcbfRow row = speedLimitRow(barrier, velocity_mps);
  const double v_max = barrier.max_speed_mps;
  const Eigen::Vector2d v = velocity_mps.head<2>();
  const Eigen::Vector2d a = acceleration_mps2.head<2>();
  row.b = barrier.rate_per_s * (row.h - lag_s * v.dot(a) / v_max);
  return row;
}

double curvedWallSpeedLimit(double max_accel_mps2, double braking_mps2, double radius_m) {
  return std::sqrt((max_accel_mps2 - braking_mps2) * radius_m);
}

}  // namespace cbf_teleop
