// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
//
// Test-only reference for cbf_teleop::solveQp(): a brute-force active-set enumeration that shares
// no code and no numerics with the solver (Householder QR from Eigen instead of closed forms), and
// a direct KKT check.
#pragma once

#include <gtest/gtest.h>

#include <Eigen/Dense>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <sstream>

#include "cbf_teleop/core/qp.h"

namespace cbf_teleop {
namespace qp_reference {

/// Length scale of a problem [units of x]: max(1, ‖u‖∞, max_i |b_i|/‖a_i‖). Tolerances on x and on
/// residuals are relative to it.
inline double problemScale(const QpProblem& p) {
  double s = std::max(1.0, p.target.cwiseAbs().maxCoeff());
  for (int i = 0; i < p.num_rows; ++i) {
    const double norm = Eigen::Vector3d(p.ax[i], p.ay[i], p.az[i]).norm();
    s = std::max(s, std::abs(p.b[i]) / norm);
  }
  return s;
}

inline Eigen::Vector3d row(const QpProblem& p, int i) {
  return Eigen::Vector3d(p.ax[i], p.ay[i], p.az[i]);
}

struct ReferenceSolution {
  bool feasible = false;
  Eigen::Vector3d x = Eigen::Vector3d::Zero();
  int size = 0;
  std::array<int, 3> rows{{-1, -1, -1}};
  std::array<double, 3> multipliers{{0.0, 0.0, 0.0}};
  /// Largest relative KKT violation of the accepted active set (0 for an exact KKT point).
  double residual = std::numeric_limits<double>::infinity();
};

namespace detail {

// Per-problem data shared by all subsets: y = W^{1/2} x, scaled unit normals m_i = W^{-1/2} a_i /
// ‖W^{-1/2} a_i‖ with right-hand sides c_i, and x-space unit rows for the feasibility test.
struct Prepared {
  int n = 0;
  Eigen::Vector3d v, isw;
  std::array<Eigen::Vector3d, kQpMaxRows> m, unit_a;
  std::array<double, kQpMaxRows> c, m_norm, unit_b, a_norm;
  double scale = 1.0;
};

inline Prepared prepare(const QpProblem& p) {
  Prepared d;
  d.n = p.num_rows;
  d.isw = p.weight.cwiseSqrt().cwiseInverse();
  d.v = p.weight.cwiseSqrt().cwiseProduct(p.target);
  d.scale = problemScale(p);
  for (int i = 0; i < d.n; ++i) {
    const Eigen::Vector3d a = row(p, i);
    d.a_norm[i] = a.norm();
    d.unit_a[i] = a / d.a_norm[i];
    d.unit_b[i] = p.b[i] / d.a_norm[i];
    const Eigen::Vector3d m = a.cwiseProduct(d.isw);
    d.m_norm[i] = m.norm();
    d.m[i] = m / d.m_norm[i];
    d.c[i] = p.b[i] / d.m_norm[i];
  }
  return d;
}

// Equality-constrained projection for the K rows in `rows`: with M = [m_k] (3×K) = Q R, the
// minimiser of ½‖y − v‖² on Mᵀy = c_S is y = v − M μ with Rᵀ R μ = Mᵀ v − c_S. Returns false when
// the normals are not linearly independent (|R_kk| of the unit columns below 1e-11). λ_k of the
// problem's scaling is μ_k / ‖W^{-1/2} a_k‖.
template <int K>
bool equalityProjection(const Prepared& d, const int* rows, Eigen::Vector3d* x,
                        std::array<double, 3>* lam) {
  Eigen::Matrix<double, 3, K> m;
  Eigen::Matrix<double, K, 1> cs;
  for (int k = 0; k < K; ++k) {
    m.col(k) = d.m[rows[k]];
    cs[k] = d.c[rows[k]];
  }
  const Eigen::HouseholderQR<Eigen::Matrix<double, 3, K>> qr(m);
  const Eigen::Matrix<double, K, K> r = qr.matrixQR().template topLeftCorner<K, K>();
  for (int k = 0; k < K; ++k) {
    if (!(std::abs(r(k, k)) > 1e-11)) return false;
  }
  const Eigen::Matrix<double, K, 1> rhs = m.transpose() * d.v - cs;
  const Eigen::Matrix<double, K, 1> xi =
      r.transpose().template triangularView<Eigen::Lower>().solve(rhs);
  const Eigen::Matrix<double, K, 1> mu = r.template triangularView<Eigen::Upper>().solve(xi);
  *x = (d.v - m * mu).cwiseProduct(d.isw);
  for (int k = 0; k < K; ++k) (*lam)[k] = mu[k] / d.m_norm[rows[k]];
  return true;
}

// Relative KKT residual of (x, λ) for an active set: the largest normalised primal violation
// (over all rows, relative to max(scale, ‖x‖∞)) and normalised negative multiplier (relative to
// the gradient it balances). Stops early (returning a value > `bound`) once it exceeds `bound`.
inline double kktResidual(const QpProblem& p, const Prepared& d, const Eigen::Vector3d& x,
                          const int* rows, int k, const std::array<double, 3>& lam, double bound) {
  if (!x.allFinite()) return std::numeric_limits<double>::infinity();
  const double scale = std::max(d.scale, x.cwiseAbs().maxCoeff());
  double res = 0.0;
  const double grad_scale =
      (p.weight.cwiseProduct(p.target - x)).norm() + p.weight.maxCoeff() * scale;
  for (int j = 0; j < k; ++j) res = std::max(res, -lam[j] * d.a_norm[rows[j]] / grad_scale);
  for (int i = 0; i < d.n && res <= bound; ++i) {
    res = std::max(res, (d.unit_a[i].dot(x) - d.unit_b[i]) / scale);
  }
  return res;
}

}  // namespace detail

/// Solves the QP of `problem` by enumerating every active set S of at most three rows.
///
/// Why this is complete: a strictly convex QP with a non-empty feasible polytope has a unique
/// minimiser x*, and the KKT conditions hold with multipliers supported on the rows active at x*:
/// W(u − x*) ∈ cone{a_i : i active}. By Carathéodory's theorem for cones, a vector of a finitely
/// generated cone in R³ is a non-negative combination of a linearly independent subset of the
/// generators, so some S with |S| ≤ 3, independent normals and λ_S ≥ 0 certifies x*; x* is then
/// the projection onto the affine set {a_iᵀx = b_i, i ∈ S} (the equality-constrained problem with
/// the same stationarity condition has a unique solution). Conversely any S whose projection is
/// primal feasible with λ_S ≥ 0 satisfies the KKT conditions, which are sufficient. Hence: if no S
/// passes, the rows have no common point.
///
/// In floating point the test is a relative residual (detail::kktResidual). Unless `exhaustive`,
/// the first S with a residual at rounding level (≤ 1e-14) is taken at once; otherwise every S is
/// visited and the one with the smallest residual is taken if that is ≤ `tol`. (With nearly
/// parallel rows several subsets pass even a tight test while their projections differ by
/// residual / angle, so the smallest residual, not the first acceptable one, is the right answer:
/// use `exhaustive` for such problems.)
inline ReferenceSolution referenceSolve(const QpProblem& p, double tol = 1e-9,
                                        bool exhaustive = false) {
  ReferenceSolution best;
  const detail::Prepared d = detail::prepare(p);
  const int n = p.num_rows;
  const double kStrict = exhaustive ? 0.0 : 1e-14;
  auto consider = [&](const int* rows, int k) -> bool {
    Eigen::Vector3d x;
    std::array<double, 3> lam{{0.0, 0.0, 0.0}};
    bool independent = true;
    switch (k) {
      case 0:
        x = p.target;
        break;
      case 1:
        independent = detail::equalityProjection<1>(d, rows, &x, &lam);
        break;
      case 2:
        independent = detail::equalityProjection<2>(d, rows, &x, &lam);
        break;
      default:
        independent = detail::equalityProjection<3>(d, rows, &x, &lam);
        break;
    }
    if (!independent) return false;
    const double res = detail::kktResidual(p, d, x, rows, k, lam, best.residual);
    if (res < best.residual) {
      best.residual = res;
      best.x = x;
      best.size = k;
      best.rows = {{-1, -1, -1}};
      for (int j = 0; j < k; ++j) {
        best.rows[j] = rows[j];
        best.multipliers[j] = lam[j];
      }
    }
    return res <= kStrict;
  };
  int rows[3] = {-1, -1, -1};
  bool done = consider(rows, 0);
  for (int i = 0; i < n && !done; ++i) {
    rows[0] = i;
    done = consider(rows, 1);
  }
  for (int i = 0; i < n && !done; ++i) {
    for (int j = i + 1; j < n && !done; ++j) {
      rows[0] = i;
      rows[1] = j;
      done = consider(rows, 2);
    }
  }
  for (int i = 0; i < n && !done; ++i) {
    for (int j = i + 1; j < n && !done; ++j) {
      for (int l = j + 1; l < n && !done; ++l) {
        rows[0] = i;
        rows[1] = j;
        rows[2] = l;
        done = consider(rows, 3);
      }
    }
  }
  best.feasible = best.residual <= tol;
  return best;
}

/// Checks the KKT conditions of `sol` for `problem` directly, each relative to problemScale():
///  - the active set has at most three distinct rows in range;
///  - dual feasibility: every multiplier ≥ 0;
///  - stationarity: ‖W(x − u) + Σ λ_k a_k‖∞ ≤ tol (‖W(x − u)‖∞ + Σ λ_k ‖a_k‖∞ + max w);
///  - primal feasibility: a_iᵀx − b_i ≤ tol ‖a_i‖ scale for every row;
///  - complementarity: each active row is tight, |a_kᵀx − b_k| ≤ tol ‖a_k‖ scale, or has λ_k = 0.
/// x must be finite.
inline ::testing::AssertionResult checkKkt(const QpProblem& p, const QpSolution& sol, double tol) {
  const Eigen::Vector3d& x = sol.x;
  if (!x.allFinite()) return ::testing::AssertionFailure() << "x is not finite";
  const double scale = std::max(problemScale(p), x.cwiseAbs().maxCoeff());
  const QpActiveSet& act = sol.active;
  if (act.size < 0 || act.size > 3) {
    return ::testing::AssertionFailure() << "active set size " << act.size;
  }
  Eigen::Vector3d grad = p.weight.cwiseProduct(x - p.target);
  double grad_scale = grad.cwiseAbs().maxCoeff() + p.weight.maxCoeff();
  for (int k = 0; k < act.size; ++k) {
    const int r = act.rows[k];
    if (r < 0 || r >= p.num_rows) {
      return ::testing::AssertionFailure() << "active row " << r << " out of range";
    }
    for (int j = 0; j < k; ++j) {
      if (act.rows[j] == r) return ::testing::AssertionFailure() << "active row " << r << " twice";
    }
    const double lam = act.multipliers[k];
    if (!(lam >= 0.0)) {
      return ::testing::AssertionFailure() << "multiplier of row " << r << " is " << lam;
    }
    const Eigen::Vector3d a = row(p, r);
    grad += lam * a;
    grad_scale += lam * a.cwiseAbs().maxCoeff();
    const double gap = std::abs(a.dot(x) - p.b[r]);
    if (lam > 0.0 && gap > tol * a.norm() * scale) {
      return ::testing::AssertionFailure()
             << "active row " << r << " is not tight: |aᵀx − b| = " << gap << ", λ = " << lam;
    }
  }
  if (grad.cwiseAbs().maxCoeff() > tol * grad_scale) {
    return ::testing::AssertionFailure()
           << "stationarity residual " << grad.transpose() << " (scale " << grad_scale << ")";
  }
  for (int i = 0; i < p.num_rows; ++i) {
    const Eigen::Vector3d a = row(p, i);
    const double viol = a.dot(x) - p.b[i];
    if (viol > tol * a.norm() * scale) {
      return ::testing::AssertionFailure() << "row " << i << " violated by " << viol;
    }
  }
  return ::testing::AssertionSuccess();
}

}  // namespace qp_reference
}  // namespace cbf_teleop
