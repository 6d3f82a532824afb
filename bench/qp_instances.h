// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
//
// Deterministic QP instances for benchmarking cbf_teleop::solveQp() (bench/bench_qp.cpp) and for
// comparing it with other solvers (an external harness includes this header). Header-only; needs
// only the standard library, Eigen and cbf_teleop/core/qp.h.
//
// Reproducibility: every number comes from std::mt19937_64 (whose output sequence the C++
// standard fixes) through +, −, ×, ÷, sqrt and floor only (no <random> distributions, no libm
// transcendental functions), so a given (num_rows, count, seed) yields bit-identical instances on
// every IEEE-754 platform and standard library, provided the compiler does not contract a·b + c
// into fused multiply-adds (the default for x86-64 without -march flags; pass
// -ffp-contract=off where FMA is enabled).
//
// makeQpInstances(n, count, seed): `count` independent problems with n rows each, identity
// weight, built around a known minimiser:
//   1. x* has coordinates uniform in [−3, 3] (an acceleration in m/s², as in the rectifier).
//   2. m = min(n, i mod 4) rows are strictly active (i = instance index, so a pool cycles through
//      0, 1, 2, 3 active rows): unit normals uniform on the sphere, accepted only if the normals
//      are well conditioned (|sin| of each pair angle > 0.3, |det| of three > 0.3), scaled by a
//      norm uniform in [0.5, 2], with b = aᵀx*; multipliers λ uniform in [0.2, 2];
//      u = x* + Σ λ_k a_k, so x* is the minimiser and these m rows are its active set.
//   3. Each remaining row draws k uniform in [0, 1): k < 0.1 and m > 0: an exact copy of a
//      random active row (degenerate: duplicate); 0.1 ≤ k < 0.2: a random normal through x*
//      (degenerate: weakly active, λ = 0); otherwise a random normal with b = aᵀx* + ‖a‖ s,
//      s uniform in [0.05, 2] (inactive at x*, but often violated at u, so a cold start adds and
//      drops rows on its way). Normals are uniform on the sphere times a norm uniform in [0.5, 2].
//   4. The rows are shuffled (Fisher–Yates).
//
// makeQpSequence(n, steps, seed): a control-loop-like sequence of slowly changing problems for
// warm-start benchmarks. n unit-ish normals around the origin with b_i ∈ [0.5, 1.5]‖a_i‖ (the
// origin is always feasible); per step every normal is rotated by a fixed small rotation
// (≈ 0.3° about a random axis), b_i breathes by a triangle wave of ±10 % with period 400 steps,
// and u moves on a circle of radius 2.5 (≈ 0.9° per step) about a random centre within 0.5 of the
// origin, so it leaves and re-enters the polytope and the active set changes every few dozen
// steps.
#pragma once

#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

#include "cbf_teleop/core/qp.h"

namespace cbf_teleop {
namespace bench {

/// Uniform numbers from std::mt19937_64 without <random> distributions (portable bit-for-bit).
class InstanceRng {
 public:
  explicit InstanceRng(std::uint64_t seed) : gen_(seed) {}
  /// Uniform in [0, 1) with 53 random bits.
  double uniform() { return static_cast<double>(gen_() >> 11) * (1.0 / 9007199254740992.0); }
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
  /// Uniform integer in [0, n).
  int below(int n) { return static_cast<int>(gen_() % static_cast<std::uint64_t>(n)); }
  /// Uniform on the unit sphere (rejection from the cube).
  Eigen::Vector3d unitVector() {
    for (;;) {
      const Eigen::Vector3d v(uniform(-1, 1), uniform(-1, 1), uniform(-1, 1));
      const double sq = v.squaredNorm();
      if (sq > 1e-4 && sq <= 1.0) return v / std::sqrt(sq);
    }
  }

 private:
  std::mt19937_64 gen_;
};

/// One benchmark problem with its known solution.
struct QpInstance {
  QpProblem problem;
  int active_rows = 0;  ///< Rows with λ > 0 at the minimiser (0…3).
  Eigen::Vector3d solution = Eigen::Vector3d::Zero();  ///< The minimiser x*.
};

namespace detail {

inline Eigen::Vector3d crossProduct(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return Eigen::Vector3d(a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2],
                         a[0] * b[1] - a[1] * b[0]);
}

inline void setRow(QpProblem& p, int i, const Eigen::Vector3d& a, double b) {
  p.ax[i] = a[0];
  p.ay[i] = a[1];
  p.az[i] = a[2];
  p.b[i] = b;
}

}  // namespace detail

/// `count` problems with `num_rows` (1…kQpMaxRows) rows each; see the file comment.
inline std::vector<QpInstance> makeQpInstances(int num_rows, int count, std::uint64_t seed) {
  InstanceRng rng(seed);
  std::vector<QpInstance> out(static_cast<std::size_t>(count));
  for (int idx = 0; idx < count; ++idx) {
    QpInstance& inst = out[static_cast<std::size_t>(idx)];
    QpProblem& p = inst.problem;
    const Eigen::Vector3d x_star(rng.uniform(-3, 3), rng.uniform(-3, 3), rng.uniform(-3, 3));
    const int m = std::min(num_rows, idx % 4);
    Eigen::Vector3d normals[3];
    for (;;) {
      for (int k = 0; k < m; ++k) normals[k] = rng.unitVector();
      bool ok = true;
      for (int i = 0; i < m; ++i) {
        for (int j = i + 1; j < m; ++j) {
          ok = ok && detail::crossProduct(normals[i], normals[j]).norm() > 0.3;
        }
      }
      if (m == 3) {
        ok = ok && std::abs(normals[0].dot(detail::crossProduct(normals[1], normals[2]))) > 0.3;
      }
      if (ok) break;
    }
    Eigen::Vector3d u = x_star;
    for (int k = 0; k < m; ++k) {
      normals[k] *= rng.uniform(0.5, 2.0);
      u += rng.uniform(0.2, 2.0) * normals[k];
      p.addRow(normals[k], normals[k].dot(x_star));
    }
    p.target = u;
    while (p.num_rows < num_rows) {
      const double kind = rng.uniform();
      if (kind < 0.1 && m > 0) {
        const int k = rng.below(m);
        p.addRow(normals[k], normals[k].dot(x_star));
      } else {
        const Eigen::Vector3d a = rng.uniform(0.5, 2.0) * rng.unitVector();
        const bool weakly_active = kind >= 0.1 && kind < 0.2;
        const double slack = weakly_active ? 0.0 : rng.uniform(0.05, 2.0) * a.norm();
        p.addRow(a, a.dot(x_star) + slack);
      }
    }
    for (int i = p.num_rows - 1; i > 0; --i) {
      const int j = rng.below(i + 1);
      const Eigen::Vector3d ai(p.ax[i], p.ay[i], p.az[i]), aj(p.ax[j], p.ay[j], p.az[j]);
      const double bi = p.b[i], bj = p.b[j];
      detail::setRow(p, i, aj, bj);
      detail::setRow(p, j, ai, bi);
    }
    inst.active_rows = m;
    inst.solution = x_star;
  }
  return out;
}

/// `steps` consecutive problems of a slowly changing sequence with `num_rows` rows; see the file
/// comment.
inline std::vector<QpProblem> makeQpSequence(int num_rows, int steps, std::uint64_t seed) {
  InstanceRng rng(seed);
  std::vector<Eigen::Vector3d> normals(static_cast<std::size_t>(num_rows));
  std::vector<double> offsets(normals.size()), phases(normals.size());
  for (std::size_t i = 0; i < normals.size(); ++i) {
    normals[i] = rng.uniform(0.5, 2.0) * rng.unitVector();
    offsets[i] = rng.uniform(0.5, 1.5) * normals[i].norm();
    phases[i] = rng.uniform(0, 400);
  }
  // Rotations from unit quaternions (w, v): R = (w² − v·v) I + 2 v vᵀ + 2 w [v]×.
  auto rotation = [](const Eigen::Vector3d& axis, double half_angle_tan) {
    const Eigen::Vector3d v0 = half_angle_tan * axis;
    const double norm = std::sqrt(1.0 + v0.squaredNorm());
    const double w = 1.0 / norm;
    const Eigen::Vector3d v = v0 / norm;
    Eigen::Matrix3d r =
        (w * w - v.squaredNorm()) * Eigen::Matrix3d::Identity() + 2.0 * v * v.transpose();
    Eigen::Matrix3d cross;
    cross << 0, -v[2], v[1], v[2], 0, -v[0], -v[1], v[0], 0;
    return Eigen::Matrix3d(r + 2.0 * w * cross);
  };
  const Eigen::Matrix3d row_step = rotation(rng.unitVector(), 0.0026);  // ≈ 0.3°
  const Eigen::Vector3d circle_axis = rng.unitVector();
  const Eigen::Matrix3d target_step = rotation(circle_axis, 0.0079);  // ≈ 0.9°
  Eigen::Vector3d radius = detail::crossProduct(circle_axis, rng.unitVector());
  radius *= 2.5 / radius.norm();
  const Eigen::Vector3d centre = 0.5 * rng.uniform() * rng.unitVector();
  std::vector<QpProblem> out(static_cast<std::size_t>(steps));
  for (int k = 0; k < steps; ++k) {
    QpProblem& p = out[static_cast<std::size_t>(k)];
    for (std::size_t i = 0; i < normals.size(); ++i) {
      // Triangle wave in [−1, 1] with period 400 steps.
      const double phase = (k + phases[i]) / 400.0;
      const double frac = phase - std::floor(phase);
      const double wave = frac < 0.5 ? 4.0 * frac - 1.0 : 3.0 - 4.0 * frac;
      p.addRow(normals[i], offsets[i] * (1.0 + 0.1 * wave));
      normals[i] = row_step * normals[i];
    }
    p.target = centre + radius;
    radius = target_step * radius;
  }
  return out;
}

}  // namespace bench
}  // namespace cbf_teleop
