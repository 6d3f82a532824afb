// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
#include "cbf_teleop/core/qp.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

#if defined(__SSE2__) && !defined(CBF_TELEOP_QP_NO_SIMD)
#include <emmintrin.h>
#define CBF_TELEOP_QP_SSE2 1
// AVX2 passes are compiled with a target attribute and chosen at run time, so the library needs
// no -march flag. They use no FMA and give bit-identical scores to the SSE2 passes.
#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__)) && \
    !defined(CBF_TELEOP_QP_NO_AVX2)
#include <immintrin.h>
#define CBF_TELEOP_QP_AVX2 1
#endif
#endif

#if defined(__GNUC__) && !defined(__clang__)
// The active-set algebra keeps three-component structs in memory between iterations. GCC's SLP
// vectoriser merges some of their scalar stores or loads into 16-byte ones, and a wide load of
// data written by narrow stores cannot be store-forwarded: a 10–20 % slowdown that comes and goes
// with unrelated changes to the struct layout. Plain scalar code is faster here. (The passes use
// intrinsics and are unaffected.)
#pragma GCC optimize("no-tree-slp-vectorize")
#endif

#if defined(__GNUC__) || defined(__clang__)
// The active-set helpers pass and return V3 by value; inlined, those stay in registers (as calls
// they go through the stack, where mixed-width stores and loads defeat store forwarding).
#define CBF_TELEOP_QP_INLINE inline __attribute__((always_inline))
#else
#define CBF_TELEOP_QP_INLINE inline
#endif

namespace cbf_teleop {
namespace {

using Eigen::Vector3d;

constexpr double kEps = std::numeric_limits<double>::epsilon();
constexpr double kInf = std::numeric_limits<double>::infinity();

// Accepted magnitudes (see QpStatus::kInvalidInput). With ‖a‖ ∈ [1e-50, 1e50] and
// w ∈ [1e-20, 1e20] the scaled normals stay within 1e±60, so the closed forms below (up to fourth
// powers of a normal) neither overflow nor underflow.
constexpr double kMinRowNormSq = 1e-100;
constexpr double kMaxRowNormSq = 1e100;
constexpr double kMinWeight = 1e-20;
constexpr double kMaxWeight = 1e20;
// |u_j| and |b_i| beyond this are invalid: the violation test squares thr = tol + 64 ε ‖x‖∞,
// which overflows to +∞ for ‖x‖∞ ≳ 1e166 and then passes every row (found by fuzz_qp: u of
// −1.8e308 against a row it violates by 1.8e308 came back kOptimal, unchanged). With |b| ≤ 1e100
// and ‖a‖ ≥ 1e-25 every vertex stays below ~1e135 and thr² finite.
constexpr double kMaxMagnitude = 1e100;

// A candidate normal is linearly dependent on the active normals when its component orthogonal to
// them is below 1e-10 of its length; with two active normals at angle θ the computed orthogonal
// component carries an error ~ε/sin θ, so the bound is widened by 1/sin θ.
constexpr double kDependenceTolSq = 1e-20;
// Warm start: an active set whose normals are closer to dependent than this is not re-used.
constexpr double kWarmDependenceTolSq = 1e-16;
// A multiplier with λ‖n‖ above −kDualTol ‖v − y‖∞ (scaled variables, where v − y = Σ λ n)
// is rounding noise of zero (see restoreDualFeasibility()).
constexpr double kDualTol = 1e-12;
// Rounding allowance of the violation test, relative to ‖x‖∞: evaluating aᵀx − b at a point that
// is the exact vertex of other rows leaves a residual of a few ε‖a‖‖x‖. Without it a row through
// an already-active vertex could be selected for a zero-length step again and again.
constexpr double kRoundingAllowance = 64.0 * kEps;

// ----- Small vectors --------------------------------------------------------------------------
// Plain three-component arithmetic: for vectors this short, Eigen's packet code spends more
// instructions on shuffles and horizontal sums than on the arithmetic.

struct V3 {
  double x, y, z;
};
inline V3 operator-(V3 a, V3 b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
inline V3 operator*(double s, V3 a) { return {s * a.x, s * a.y, s * a.z}; }
inline V3 mul(V3 a, V3 b) { return {a.x * b.x, a.y * b.y, a.z * b.z}; }
inline double dot(V3 a, V3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
inline double sq(V3 a) { return dot(a, a); }
inline V3 cross(V3 a, V3 b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
inline double maxAbs(V3 a) { return std::max({std::abs(a.x), std::abs(a.y), std::abs(a.z)}); }
inline V3 toV3(const Eigen::Vector3d& v) { return {v[0], v[1], v[2]}; }

// take ? a : b without a branch (compilers turn the plain ternary on doubles into one).
inline double select(bool take, double a, double b) {
  std::uint64_t ua, ub;
  std::memcpy(&ua, &a, sizeof ua);
  std::memcpy(&ub, &b, sizeof ub);
  const std::uint64_t mask = 0 - static_cast<std::uint64_t>(take);
  const std::uint64_t r = (ua & mask) | (ub & ~mask);
  double out;
  std::memcpy(&out, &r, sizeof out);
  return out;
}

// ----- Active set -------------------------------------------------------------------------------

// The factors of two active rows n₀, n₁ (see ActiveSet below).
struct LineFactors {
  V3 c, d1;
  double g01, cc, inv_cc;
};

CBF_TELEOP_QP_INLINE LineFactors lineFactors(V3 n0, V3 n1) {
  LineFactors f;
  f.c = cross(n0, n1);
  f.d1 = cross(f.c, n0);
  f.g01 = dot(n0, n1);
  // n₁·d₁ = ‖c‖² in exact arithmetic; this form is the one project() divides by.
  f.cc = dot(n1, f.d1);
  f.inv_cc = 1.0 / f.cc;
  return f;
}

// The factors of three active rows, given the line direction c = n₀ × n₁ of the first two.
struct VertexFactors {
  V3 e0, e1;
  double det, inv_det;
};

CBF_TELEOP_QP_INLINE VertexFactors vertexFactors(V3 n0, V3 n1, V3 n2, V3 c) {
  VertexFactors f;
  f.e0 = cross(n1, n2);
  f.e1 = cross(n2, n0);
  f.det = dot(n2, c);
  f.inv_det = 1.0 / f.det;
  return f;
}

// The active set in the scaled variables y = W^{1/2} x (identity Hessian), with the closed-form
// factorisation of its normals n_k (columns of N). For k ≥ 1: g₀ = ‖n₀‖². For k ≥ 2:
// c = n₀ × n₁ (direction of the line of rows 0, 1), d₀ = n₁ × c and d₁ = c × n₀, so that
// n_i·d_j = ‖c‖² δ_ij, and g₀₁ = n₀·n₁. For k = 3: e_i = n_{i+1} × n_{i+2}, the rows of
// det(N) N⁻¹, with det(N) = n₂·c (e₂ = c).
struct ActiveSet {
  int k = 0;
  int row[3] = {-1, -1, -1};
  V3 n[3];
  double b[3];
  double lam[3] = {0.0, 0.0, 0.0};
  double nn[3] = {0.0, 0.0, 0.0};  // ‖n_k‖²
  double saved_weight[3];  // The row's selection weight while it is active (see appendActive()).
  // Factors, valid for the current k only (zero-initialised so that no path reads garbage).
  double g0 = 0.0, inv_g0 = 0.0;  // k ≥ 1
  LineFactors line = {};          // k ≥ 2 (d₀ is formed where it is needed)
  double g1 = 0.0;                // k ≥ 2: ‖n₁‖²
  double dep_scale = 0.0;         // k = 1, 2: dependence test ‖z‖² ≤ dep_scale ‖n_p‖².
  VertexFactors vertex = {};      // k = 3
};

CBF_TELEOP_QP_INLINE void factorise1(ActiveSet& s) {
  s.g0 = s.nn[0];
  s.inv_g0 = 1.0 / s.g0;
  s.dep_scale = kDependenceTolSq;
}

CBF_TELEOP_QP_INLINE void setLine(ActiveSet& s, const LineFactors& f) {
  s.line = f;
  s.g1 = s.nn[1];
  s.dep_scale = kDependenceTolSq * s.g0 * s.g1 * f.inv_cc;
}

CBF_TELEOP_QP_INLINE void factorise2(ActiveSet& s) { setLine(s, lineFactors(s.n[0], s.n[1])); }

CBF_TELEOP_QP_INLINE void factorise3(ActiveSet& s) {
  s.vertex = vertexFactors(s.n[0], s.n[1], s.n[2], s.line.c);
}

CBF_TELEOP_QP_INLINE void factorise(ActiveSet& s) {
  if (s.k >= 1) factorise1(s);
  if (s.k >= 2) factorise2(s);
  if (s.k == 3) factorise3(s);
}

// λ = N⁻¹ (v − y) for k = 3. Cramer's rule alone is not backward stable for nearly dependent
// normals; there one step of iterative refinement brings the stationarity residual back to
// rounding level.
CBF_TELEOP_QP_INLINE void vertexMultipliers(ActiveSet& s, V3 v, V3 y) {
  const V3 g = v - y;
  s.lam[0] = dot(g, s.vertex.e0) * s.vertex.inv_det;
  s.lam[1] = dot(g, s.vertex.e1) * s.vertex.inv_det;
  s.lam[2] = dot(g, s.line.c) * s.vertex.inv_det;
  // Needed only when the normals are far from orthogonal: det² < 1e-4 ‖n₀‖²‖n₁‖²‖n₂‖².
  if (s.vertex.det * s.vertex.det < 1e-4 * s.g0 * s.g1 * s.nn[2]) {
    const V3 r = g - s.lam[0] * s.n[0] - s.lam[1] * s.n[1] - s.lam[2] * s.n[2];
    s.lam[0] += dot(r, s.vertex.e0) * s.vertex.inv_det;
    s.lam[1] += dot(r, s.vertex.e1) * s.vertex.inv_det;
    s.lam[2] += dot(r, s.line.c) * s.vertex.inv_det;
  }
}

// Equality-constrained projection of v onto {y : n_kᵀ y = b_k, k active}: y = v − N λ.
// Built up one row at a time — onto plane 0, then within it along d₁ (⊥ n₀) onto plane 1, then
// along the line direction c (⊥ n₀, n₁) onto plane 2 — each step dividing by the exact
// directional derivative it uses. Unlike the explicit forms (Σ b_k e_k / det, or Cramer's rule on
// the Gram matrix), this keeps the residuals of the active rows at rounding level even for nearly
// parallel normals, where those forms cancel to ~ε/sin θ; a larger residual would make the
// near-copies of an active row look violated and the method cycle.
// One stage of project(): moves y along d onto the plane n·y = b, where inv = 1/(n·d); returns
// the step length.
CBF_TELEOP_QP_INLINE double stepOnto(V3& y, V3 n, double b, double inv, V3 d) {
  const double t = (dot(n, y) - b) * inv;
  y = y - t * d;
  return t;
}

CBF_TELEOP_QP_INLINE V3 project(ActiveSet& s, V3 v) {
  if (s.k == 0) return v;
  V3 y = v;
  const double alpha = stepOnto(y, s.n[0], s.b[0], s.inv_g0, s.n[0]);
  if (s.k == 1) {
    s.lam[0] = alpha;
    return y;
  }
  // d₁ = c × n₀ = g₀ n₁ − g₀₁ n₀, so a step −t d₁ adds t g₀ to λ₁ and −t g₀₁ to λ₀.
  const double t = stepOnto(y, s.n[1], s.b[1], s.line.inv_cc, s.line.d1);
  if (s.k == 2) {
    s.lam[0] = alpha - t * s.line.g01;
    s.lam[1] = t * s.g0;
    return y;
  }
  stepOnto(y, s.n[2], s.b[2], s.vertex.inv_det, s.line.c);
  vertexMultipliers(s, v, y);
  return y;
}

CBF_TELEOP_QP_INLINE void removeActive(ActiveSet& s, int j, double* weight) {
  weight[s.row[j]] = s.saved_weight[j];
  for (int i = j; i + 1 < s.k && i < 2; ++i) {
    s.row[i] = s.row[i + 1];
    s.n[i] = s.n[i + 1];
    s.b[i] = s.b[i + 1];
    s.lam[i] = s.lam[i + 1];
    s.nn[i] = s.nn[i + 1];
    s.saved_weight[i] = s.saved_weight[i + 1];
  }
  --s.k;
  s.row[s.k] = -1;
  s.lam[s.k] = 0.0;
  s.nn[s.k] = 0.0;
  // Only the factors of rows that moved are recomputed.
  if (j == 0 && s.k >= 1) factorise1(s);
  if (j <= 1 && s.k >= 2) factorise2(s);
}

// Stores a row as active slot s.k and increments k, without the factors.
CBF_TELEOP_QP_INLINE void placeActive(ActiveSet& s, int row, V3 n, double nn, double b,
                                      double* weight) {
  s.row[s.k] = row;
  s.n[s.k] = n;
  s.b[s.k] = b;
  s.lam[s.k] = 0.0;
  s.nn[s.k] = nn;
  s.saved_weight[s.k] = weight[row];
  // Active rows are tight by construction; a zero selection weight keeps rounding noise in their
  // residual from ever selecting them again.
  weight[row] = 0.0;
  ++s.k;
}

CBF_TELEOP_QP_INLINE void appendActive(ActiveSet& s, int row, V3 n, double nn, double b,
                                       double* weight) {
  placeActive(s, row, n, nn, b, weight);
  if (s.k == 1) factorise1(s);
  if (s.k == 2) factorise2(s);
  if (s.k == 3) factorise3(s);
}

// ----- Passes over the rows -------------------------------------------------------------------
//
// A pass evaluates every row at x and writes its score (v_i w_i) |v_i| (v_i = a_iᵀx − b_i) to
// score[], returning the largest. The selection weight w_i = 2^-⌊log₂‖a_i‖²⌋ is a power of two
// with w_i ‖a_i‖² ∈ [1, 2), made from the exponent bits (no division): the score is the signed
// squared distance of x to the plane, overestimated by less than 2×, which is all the choice of
// the row to add needs; the tolerance test is then exact (selectRow()). Lanes past n (up to
// round_up(n, 4), all within the arrays) and active rows have w = 0, so their score is 0, or NaN
// for garbage, and max(score, m) in the maxpd operand order returns m for a NaN score.
// Scaling v by the power of two first is exact and keeps the product from underflowing while the
// distance itself is representable: (v |v|) w would lose a violation of 1e-170 against a row of
// norm 1e-50 (a distance of 1e-120) to v² = 0. Every test of a violation below is written the
// same way, so the undetectable violations are the distances below ~1e-162 (QpSettings).
//
// The first pass also validates the rows (‖a_i‖² within range, |b_i| ≤ kMaxMagnitude, both false
// for NaN) and writes the weights.

constexpr std::uint64_t kExponentMask = 0x7ff0000000000000ULL;
constexpr std::uint64_t kTwiceBias = 0x7fe0000000000000ULL;  // 2046 << 52

struct ScalarKernels {
  static double weightOf(double nn) {
    std::uint64_t bits;
    std::memcpy(&bits, &nn, sizeof bits);
    bits = kTwiceBias - (bits & kExponentMask);
    double w;
    std::memcpy(&w, &bits, sizeof w);
    return w;
  }
  static bool firstPass(const QpProblem& p, int n, const Vector3d& x, double* weight, double* score,
                        double* max_score) {
    bool ok = true;
    double m = 0.0;
    for (int i = 0; i < ((n + 3) & ~3); ++i) {
      if (i >= n) {
        weight[i] = 0.0;
        score[i] = 0.0;
        continue;
      }
      const double nn = p.ax[i] * p.ax[i] + p.ay[i] * p.ay[i] + p.az[i] * p.az[i];
      ok &= nn >= kMinRowNormSq && nn <= kMaxRowNormSq && std::abs(p.b[i]) <= kMaxMagnitude;
      weight[i] = weightOf(nn);
      const double v = p.ax[i] * x[0] + p.ay[i] * x[1] + p.az[i] * x[2] - p.b[i];
      score[i] = (v * weight[i]) * std::abs(v);
      if (score[i] > m) m = score[i];
    }
    *max_score = m;
    return ok;
  }
  static double scorePass(const QpProblem& p, const double* weight, int n4, const Vector3d& x,
                          double* score) {
    double m = 0.0;
    for (int i = 0; i < n4; ++i) {
      const double v = p.ax[i] * x[0] + p.ay[i] * x[1] + p.az[i] * x[2] - p.b[i];
      score[i] = (v * weight[i]) * std::abs(v);
      if (score[i] > m) m = score[i];
    }
    return m;
  }
  static int argMax(const double* score, int n4, double max_score) {
    for (int i = 0; i < n4; ++i) {
      if (score[i] == max_score) return i;
    }
    return 0;
  }
};

#if defined(CBF_TELEOP_QP_SSE2)
struct Sse2Kernels {
  static bool firstPass(const QpProblem& p, int n, const Vector3d& x, double* weight, double* score,
                        double* max_score) {
    const double* ax = p.ax.data();
    const double* ay = p.ay.data();
    const double* az = p.az.data();
    const double* b = p.b.data();
    const __m128d x0 = _mm_set1_pd(x[0]);
    const __m128d x1 = _mm_set1_pd(x[1]);
    const __m128d x2 = _mm_set1_pd(x[2]);
    const __m128d lo = _mm_set1_pd(kMinRowNormSq);
    const __m128d hi = _mm_set1_pd(kMaxRowNormSq);
    const __m128d big = _mm_set1_pd(kMaxMagnitude);
    const __m128d abs_mask = _mm_castsi128_pd(_mm_set1_epi64x(0x7fffffffffffffffLL));
    const __m128i exp_mask = _mm_set1_epi64x(static_cast<long long>(kExponentMask));
    const __m128i twice_bias = _mm_set1_epi64x(static_cast<long long>(kTwiceBias));
    const __m128d rows = _mm_set1_pd(static_cast<double>(n));
    const __m128d two = _mm_set1_pd(2.0);
    __m128d idx = _mm_set_pd(1.0, 0.0);
    __m128d fail = _mm_setzero_pd();
    __m128d m = _mm_setzero_pd();
    const int n4 = (n + 3) & ~3;
    for (int i = 0; i < n4; i += 2) {
      const __m128d in_range = _mm_cmplt_pd(idx, rows);
      idx = _mm_add_pd(idx, two);
      const __m128d a0 = _mm_loadu_pd(ax + i);
      const __m128d a1 = _mm_loadu_pd(ay + i);
      const __m128d a2 = _mm_loadu_pd(az + i);
      const __m128d bb = _mm_loadu_pd(b + i);
      const __m128d nn =
          _mm_add_pd(_mm_add_pd(_mm_mul_pd(a0, a0), _mm_mul_pd(a1, a1)), _mm_mul_pd(a2, a2));
      // The "not" comparisons are true for NaN.
      const __m128d bad = _mm_or_pd(_mm_or_pd(_mm_cmpnge_pd(nn, lo), _mm_cmpnle_pd(nn, hi)),
                                    _mm_cmpnle_pd(_mm_and_pd(bb, abs_mask), big));
      fail = _mm_or_pd(fail, _mm_and_pd(bad, in_range));
      const __m128d w = _mm_and_pd(_mm_castsi128_pd(_mm_sub_epi64(
                                       twice_bias, _mm_and_si128(_mm_castpd_si128(nn), exp_mask))),
                                   in_range);
      _mm_storeu_pd(weight + i, w);
      const __m128d v = _mm_sub_pd(
          _mm_add_pd(_mm_add_pd(_mm_mul_pd(a0, x0), _mm_mul_pd(a1, x1)), _mm_mul_pd(a2, x2)), bb);
      const __m128d sc = _mm_mul_pd(_mm_mul_pd(v, w), _mm_and_pd(v, abs_mask));
      _mm_storeu_pd(score + i, sc);
      m = _mm_max_pd(sc, m);
    }
    m = _mm_max_pd(m, _mm_unpackhi_pd(m, m));
    *max_score = _mm_cvtsd_f64(m);
    return _mm_movemask_pd(fail) == 0;
  }

  static double scorePass(const QpProblem& p, const double* weight, int n4, const Vector3d& x,
                          double* score) {
    const double* ax = p.ax.data();
    const double* ay = p.ay.data();
    const double* az = p.az.data();
    const double* b = p.b.data();
    const __m128d x0 = _mm_set1_pd(x[0]);
    const __m128d x1 = _mm_set1_pd(x[1]);
    const __m128d x2 = _mm_set1_pd(x[2]);
    const __m128d abs_mask = _mm_castsi128_pd(_mm_set1_epi64x(0x7fffffffffffffffLL));
    // Two independent accumulators for instruction-level parallelism.
    __m128d ma = _mm_setzero_pd(), mb = _mm_setzero_pd();
    auto step = [&](int i, __m128d& m) {
      const __m128d v = _mm_sub_pd(_mm_add_pd(_mm_add_pd(_mm_mul_pd(_mm_loadu_pd(ax + i), x0),
                                                         _mm_mul_pd(_mm_loadu_pd(ay + i), x1)),
                                              _mm_mul_pd(_mm_loadu_pd(az + i), x2)),
                                   _mm_loadu_pd(b + i));
      const __m128d sc =
          _mm_mul_pd(_mm_mul_pd(v, _mm_loadu_pd(weight + i)), _mm_and_pd(v, abs_mask));
      _mm_storeu_pd(score + i, sc);
      m = _mm_max_pd(sc, m);
    };
    for (int i = 0; i < n4; i += 4) {
      step(i, ma);
      step(i + 2, mb);
    }
    ma = _mm_max_pd(ma, mb);
    ma = _mm_max_pd(ma, _mm_unpackhi_pd(ma, ma));
    return _mm_cvtsd_f64(ma);
  }

  // Branch-free over the pairs, so where the maximum sits costs no misprediction.
  static int argMax(const double* score, int n4, double max_score) {
    const __m128d m = _mm_set1_pd(max_score);
    unsigned mask = 0;
    for (int i = 0; i < n4; i += 2) {
      mask |= static_cast<unsigned>(_mm_movemask_pd(_mm_cmpeq_pd(_mm_loadu_pd(score + i), m))) << i;
    }
    return mask == 0 ? 0 : __builtin_ctz(mask);
  }
};
#endif

#if defined(CBF_TELEOP_QP_AVX2)
#define CBF_TELEOP_QP_AVX2_TARGET __attribute__((target("avx2")))
struct Avx2Kernels {
  CBF_TELEOP_QP_AVX2_TARGET static bool firstPass(const QpProblem& p, int n, const Vector3d& x,
                                                  double* weight, double* score,
                                                  double* max_score) {
    const double* ax = p.ax.data();
    const double* ay = p.ay.data();
    const double* az = p.az.data();
    const double* b = p.b.data();
    const __m256d x0 = _mm256_set1_pd(x[0]);
    const __m256d x1 = _mm256_set1_pd(x[1]);
    const __m256d x2 = _mm256_set1_pd(x[2]);
    const __m256d lo = _mm256_set1_pd(kMinRowNormSq);
    const __m256d hi = _mm256_set1_pd(kMaxRowNormSq);
    const __m256d big = _mm256_set1_pd(kMaxMagnitude);
    const __m256d abs_mask = _mm256_castsi256_pd(_mm256_set1_epi64x(0x7fffffffffffffffLL));
    const __m256i exp_mask = _mm256_set1_epi64x(static_cast<long long>(kExponentMask));
    const __m256i twice_bias = _mm256_set1_epi64x(static_cast<long long>(kTwiceBias));
    const __m256d rows = _mm256_set1_pd(static_cast<double>(n));
    const __m256d four = _mm256_set1_pd(4.0);
    __m256d idx = _mm256_set_pd(3.0, 2.0, 1.0, 0.0);
    __m256d fail = _mm256_setzero_pd();
    __m256d m = _mm256_setzero_pd();
    const int n4 = (n + 3) & ~3;
    for (int i = 0; i < n4; i += 4) {
      const __m256d in_range = _mm256_cmp_pd(idx, rows, _CMP_LT_OQ);
      idx = _mm256_add_pd(idx, four);
      const __m256d a0 = _mm256_loadu_pd(ax + i);
      const __m256d a1 = _mm256_loadu_pd(ay + i);
      const __m256d a2 = _mm256_loadu_pd(az + i);
      const __m256d bb = _mm256_loadu_pd(b + i);
      const __m256d nn = _mm256_add_pd(_mm256_add_pd(_mm256_mul_pd(a0, a0), _mm256_mul_pd(a1, a1)),
                                       _mm256_mul_pd(a2, a2));
      const __m256d bad = _mm256_or_pd(
          _mm256_or_pd(_mm256_cmp_pd(nn, lo, _CMP_NGE_UQ), _mm256_cmp_pd(nn, hi, _CMP_NLE_UQ)),
          _mm256_cmp_pd(_mm256_and_pd(bb, abs_mask), big, _CMP_NLE_UQ));
      fail = _mm256_or_pd(fail, _mm256_and_pd(bad, in_range));
      const __m256d w =
          _mm256_and_pd(_mm256_castsi256_pd(_mm256_sub_epi64(
                            twice_bias, _mm256_and_si256(_mm256_castpd_si256(nn), exp_mask))),
                        in_range);
      _mm256_storeu_pd(weight + i, w);
      const __m256d v =
          _mm256_sub_pd(_mm256_add_pd(_mm256_add_pd(_mm256_mul_pd(a0, x0), _mm256_mul_pd(a1, x1)),
                                      _mm256_mul_pd(a2, x2)),
                        bb);
      const __m256d sc = _mm256_mul_pd(_mm256_mul_pd(v, w), _mm256_and_pd(v, abs_mask));
      _mm256_storeu_pd(score + i, sc);
      m = _mm256_max_pd(sc, m);
    }
    __m128d h = _mm_max_pd(_mm256_extractf128_pd(m, 1), _mm256_castpd256_pd128(m));
    h = _mm_max_pd(h, _mm_unpackhi_pd(h, h));
    *max_score = _mm_cvtsd_f64(h);
    return _mm256_movemask_pd(fail) == 0;
  }

  CBF_TELEOP_QP_AVX2_TARGET static double scorePass(const QpProblem& p, const double* weight,
                                                    int n4, const Vector3d& x, double* score) {
    const double* ax = p.ax.data();
    const double* ay = p.ay.data();
    const double* az = p.az.data();
    const double* b = p.b.data();
    const __m256d x0 = _mm256_set1_pd(x[0]);
    const __m256d x1 = _mm256_set1_pd(x[1]);
    const __m256d x2 = _mm256_set1_pd(x[2]);
    const __m256d abs_mask = _mm256_castsi256_pd(_mm256_set1_epi64x(0x7fffffffffffffffLL));
    __m256d m = _mm256_setzero_pd();
    for (int i = 0; i < n4; i += 4) {
      const __m256d v =
          _mm256_sub_pd(_mm256_add_pd(_mm256_add_pd(_mm256_mul_pd(_mm256_loadu_pd(ax + i), x0),
                                                    _mm256_mul_pd(_mm256_loadu_pd(ay + i), x1)),
                                      _mm256_mul_pd(_mm256_loadu_pd(az + i), x2)),
                        _mm256_loadu_pd(b + i));
      const __m256d sc =
          _mm256_mul_pd(_mm256_mul_pd(v, _mm256_loadu_pd(weight + i)), _mm256_and_pd(v, abs_mask));
      _mm256_storeu_pd(score + i, sc);
      m = _mm256_max_pd(sc, m);
    }
    __m128d h = _mm_max_pd(_mm256_extractf128_pd(m, 1), _mm256_castpd256_pd128(m));
    h = _mm_max_pd(h, _mm_unpackhi_pd(h, h));
    return _mm_cvtsd_f64(h);
  }

  CBF_TELEOP_QP_AVX2_TARGET static int argMax(const double* score, int n4, double max_score) {
    const __m256d m = _mm256_set1_pd(max_score);
    unsigned mask = 0;
    for (int i = 0; i < n4; i += 4) {
      mask |= static_cast<unsigned>(
                  _mm256_movemask_pd(_mm256_cmp_pd(_mm256_loadu_pd(score + i), m, _CMP_EQ_OQ)))
              << i;
    }
    return mask == 0 ? 0 : __builtin_ctz(mask);
  }
};

bool cpuHasAvx2() {
  __builtin_cpu_init();
  return __builtin_cpu_supports("avx2");
}
#endif

// Index of the row to add at x, or −1 when no row is violated by more than thr·‖a‖. A score
// overestimates the squared distance by less than 2×: max_score ≤ thr² proves that no row is
// violated, max_score > 2 thr² that the argmax row is. In between (the largest violation within
// √2 of the tolerance) every row is tested exactly.
template <typename Kernels>
CBF_TELEOP_QP_INLINE int selectRow(const QpProblem& p, const double* weight, const double* score,
                                   int n, V3 x, double thr, double max_score) {
  const double thr2 = thr * thr;
  if (!(max_score > thr2)) return -1;
  const int n4 = (n + 3) & ~3;
  if (max_score > 2.0 * thr2) return Kernels::argMax(score, n4, max_score);
  int row = -1;
  for (int i = 0; i < n; ++i) {
    const double v = p.ax[i] * x.x + p.ay[i] * x.y + p.az[i] * x.z - p.b[i];
    const double nn = p.ax[i] * p.ax[i] + p.ay[i] * p.ay[i] + p.az[i] * p.az[i];
    if (weight[i] != 0.0 && v > 0.0 && (v * weight[i]) * v > thr2 * (nn * weight[i]) &&
        (row < 0 || score[i] > score[row])) {
      row = i;
    }
  }
  return row;
}

// ----- The solver -------------------------------------------------------------------------------

// Whether a multiplier is negative beyond rounding, λ‖n‖ < −kDualTol ‖v − y‖∞ (the test of
// restoreDualFeasibility(), squared to avoid square roots).
CBF_TELEOP_QP_INLINE bool clearlyNegative(const ActiveSet& s, V3 v, V3 y) {
  const double tol = kDualTol * maxAbs(v - y);
  // Unrolled over all three slots (unused ones have λ = 0): a loop over k would mispredict.
  auto negative = [&](int i) {
    return (s.lam[i] < 0.0) & (s.lam[i] * s.lam[i] * s.nn[i] > tol * tol);
  };
  return negative(0) | negative(1) | negative(2);
}

// Dual feasibility is the invariant of the method: drops the most negative multiplier (and
// re-projects) until none is negative beyond rounding, and returns the number of rows dropped.
// A multiplier that is zero up to rounding (a weakly active row) is set to zero instead.
__attribute__((noinline)) int restoreDualFeasibility(ActiveSet& s, V3 v, V3& y, double* weight) {
  int dropped = 0;
  for (;;) {
    const double dual_tol = kDualTol * maxAbs(v - y);
    int j = -1;
    double worst = 0.0;
    for (int i = 0; i < s.k; ++i) {
      const double scaled = s.lam[i] * std::sqrt(s.nn[i]);
      if (scaled < -dual_tol && scaled < worst) {
        worst = scaled;
        j = i;
      }
    }
    if (j < 0) break;
    removeActive(s, j, weight);
    ++dropped;
    y = project(s, v);
  }
  for (int i = 0; i < 3; ++i) s.lam[i] = std::max(s.lam[i], 0.0);
  return dropped;
}

// After a full step: in exact arithmetic the multipliers are ≥ 0. Among nearly dependent normals
// a dual step taken as if they were dependent can leave one clearly negative; that row is dropped
// (a later pass adds it back if it is violated), which keeps the returned multipliers consistent
// with x. Rounding noise below zero is clamped. Returns the number of rows dropped.
CBF_TELEOP_QP_INLINE int settleMultipliers(ActiveSet& s, V3 v, V3& y, double* weight) {
  const int dropped = clearlyNegative(s, v, y) ? restoreDualFeasibility(s, v, y, weight) : 0;
  for (int i = 0; i < 3; ++i) s.lam[i] = std::max(s.lam[i], 0.0);
  return dropped;
}

// Whether adding the row with normal np is a full step along a primal direction from the current
// active set (k = 1 or 2): np has a component z orthogonal to the active normals (not dependent)
// and no active multiplier reaches zero first (no blocking row). If so, takes it: appends the row
// and projects. Tests with the quantities of the current k only; generalStep() does the rest.
CBF_TELEOP_QP_INLINE bool tryFullStep(ActiveSet& s, int row, V3 np, double bp, double nnp, V3 v,
                                      V3& y, double* weight) {
  // The new factors, y and λ are computed in registers (the same arithmetic as appendActive()
  // and project()) and stored afterwards, off the path to the next pass.
  const double viol = dot(np, y) - bp;
  if (s.k == 1) {
    const V3 n0 = s.n[0];
    const double r = dot(n0, np) * s.inv_g0;
    const double zz = sq(np - r * n0);
    const bool full = (zz > s.dep_scale * nnp) & !((r > 0.0) & (s.lam[0] * zz < viol * r));
    if (!full) return false;
    const LineFactors f = lineFactors(n0, np);
    V3 w = v;
    const double alpha = stepOnto(w, n0, s.b[0], s.inv_g0, n0);
    const double t = stepOnto(w, np, bp, f.inv_cc, f.d1);
    y = w;
    placeActive(s, row, np, nnp, bp, weight);
    setLine(s, f);
    s.lam[0] = alpha - t * f.g01;
    s.lam[1] = t * s.g0;
    return true;
  }
  if (s.k == 2) {
    const double cn = dot(s.line.c, np) * s.line.inv_cc;
    const double zz = sq(cn * s.line.c);  // ‖z‖², z = (c·n_p / ‖c‖²) c, as generalStep() forms it
    const double r0 = dot(np, cross(s.n[1], s.line.c)) * s.line.inv_cc;  // d₀ = n₁ × c
    const double r1 = dot(np, s.line.d1) * s.line.inv_cc;
    const bool full = (zz > s.dep_scale * nnp) & !((r0 > 0.0) & (s.lam[0] * zz < viol * r0)) &
                      !((r1 > 0.0) & (s.lam[1] * zz < viol * r1));
    if (!full) return false;
    const VertexFactors f = vertexFactors(s.n[0], s.n[1], np, s.line.c);
    V3 w = v;
    stepOnto(w, s.n[0], s.b[0], s.inv_g0, s.n[0]);
    stepOnto(w, s.n[1], s.b[1], s.line.inv_cc, s.line.d1);
    stepOnto(w, np, bp, f.inv_det, s.line.c);
    y = w;
    placeActive(s, row, np, nnp, bp, weight);
    s.vertex = f;
    vertexMultipliers(s, v, w);
    return true;
  }
  if (s.k != 0) return false;
  appendActive(s, row, np, nnp, bp, weight);
  y = project(s, v);
  return true;
}

// Adds the row with normal np in general (the Goldfarb–Idnani add step): a full step makes it
// active; a partial step (a multiplier reaches zero first) or a dual-only step (np depends on
// the active normals) drops the blocking row and tries again with the smaller active set.
// Counts every change in `iterations`; returns kInfeasible when the dual is unbounded (the rows
// have no common point) and kIterationLimit at max_iterations.
__attribute__((noinline)) QpStatus generalStep(ActiveSet& s, int row, V3 np, double bp, double nnp,
                                               V3 v, V3& y, double* weight, int max_iterations,
                                               int& iterations) {
  for (;;) {
    if (iterations >= max_iterations) return QpStatus::kIterationLimit;
    if (s.k == 0) {
      appendActive(s, row, np, nnp, bp, weight);
      y = project(s, v);
      s.lam[0] = std::max(s.lam[0], 0.0);
      ++iterations;
      return QpStatus::kOptimal;
    }
    // np = z + N r with z ⊥ span(N); a step of length t moves y by −t z and λ by −t r (and
    // the new multiplier by +t).
    V3 z = {0.0, 0.0, 0.0};
    double r0, r1 = 0.0, r2 = 0.0;
    bool dependent;
    if (s.k == 1) {
      r0 = dot(s.n[0], np) * s.inv_g0;
      z = np - r0 * s.n[0];
      dependent = sq(z) <= s.dep_scale * nnp;
    } else if (s.k == 2) {
      r0 = dot(np, cross(s.n[1], s.line.c)) * s.line.inv_cc;  // d₀ = n₁ × c
      r1 = dot(np, s.line.d1) * s.line.inv_cc;
      z = (dot(s.line.c, np) * s.line.inv_cc) * s.line.c;
      dependent = sq(z) <= s.dep_scale * nnp;
    } else {
      r0 = dot(np, s.vertex.e0) * s.vertex.inv_det;
      r1 = dot(np, s.vertex.e1) * s.vertex.inv_det;
      r2 = dot(np, s.line.c) * s.vertex.inv_det;
      dependent = true;
    }
    // Blocking row: the smallest λ_j / r_j over r_j > 0, compared without division (the
    // sentinel 1/0 stands for +∞; unused entries have r = 0). Selects rather than branches:
    // the outcome is data-dependent.
    int j = -1;
    double lj = 1.0, rj = 0.0;
    auto consider = [&](int i, double r) {
      const bool take = (r > 0.0) & (s.lam[i] * rj < lj * r);
      j = take ? i : j;
      lj = select(take, s.lam[i], lj);
      rj = select(take, r, rj);
    };
    consider(0, r0);
    consider(1, r1);
    consider(2, r2);
    if (dependent) {
      // No primal direction: only a dual step, limited by a blocking row. Without one the
      // dual is unbounded along this ray, so the rows have no common point.
      if (j < 0) return QpStatus::kInfeasible;
    } else {
      const double viol = dot(np, y) - bp;
      // With no blocking row (j = −1, lj = 1, rj = 0) this is never true.
      const bool partial = lj * sq(z) < viol * rj;
      if (!partial) {
        // Full step. y and λ follow from the new active set alone (the projection of v onto
        // its affine hull), recomputed in closed form rather than updated, so rounding does
        // not accumulate over iterations.
        appendActive(s, row, np, nnp, bp, weight);
        y = project(s, v);
        iterations += 1 + settleMultipliers(s, v, y, weight);
        return QpStatus::kOptimal;
      }
      // Partial step: a multiplier reaches zero before `row` becomes tight.
      y = y - (lj / rj) * z;
    }
    const double t = lj / rj;
    s.lam[0] -= t * r0;
    s.lam[1] -= t * r1;
    s.lam[2] -= t * r2;
    removeActive(s, j, weight);
    ++iterations;
    // The common continuation, a swap (the row now enters with a full step), takes the inline
    // full step; the same decisions in the same arithmetic as the loop's.
    if (s.k > 0 && iterations < max_iterations && tryFullStep(s, row, np, bp, nnp, v, y, weight)) {
      iterations += 1 + settleMultipliers(s, v, y, weight);
      return QpStatus::kOptimal;
    }
  }
}
// The dual active-set method of Goldfarb and Idnani (Math. Programming 27, 1983) for
// min ½‖y − v‖² s.t. n_iᵀ y ≤ b_i, n_i = W^{-1/2} a_i, y = W^{1/2} x. The multipliers of the
// scaled problem equal those of W(x − u) + Σ λ a = 0, so they need no conversion.
template <bool kWeighted, typename Kernels>
QpSolution solveImpl(const QpProblem& p, const QpSettings& settings, const QpActiveSet* warm) {
  const int n = p.num_rows;
  const int n4 = (n + 3) & ~3;
  alignas(32) double weight[kQpMaxRows];
  alignas(32) double score[kQpMaxRows];
  double max_score;
  QpSolution sol;
  if (!Kernels::firstPass(p, n, p.target, weight, score, &max_score)) return sol;
  const double tol = settings.feasibility_tolerance;
  const int first_row =
      selectRow<Kernels>(p, weight, score, n, toV3(p.target),
                         tol + kRoundingAllowance * maxAbs(toV3(p.target)), max_score);
  if (first_row < 0) {
    // u satisfies every row, so it is the minimiser: the common case of a safe input, returned
    // unchanged (bit for bit, warm start or not).
    sol.status = QpStatus::kOptimal;
    sol.x = p.target;
    return sol;
  }

  V3 isw = {1.0, 1.0, 1.0};
  V3 v = toV3(p.target);
  if (kWeighted) {
    const V3 sw = {std::sqrt(p.weight[0]), std::sqrt(p.weight[1]), std::sqrt(p.weight[2])};
    isw = {1.0 / sw.x, 1.0 / sw.y, 1.0 / sw.z};
    v = mul(sw, v);
  }
  auto toX = [&](V3 y) { return kWeighted ? mul(y, isw) : y; };
  auto normal = [&](int i) {
    const V3 a = {p.ax[i], p.ay[i], p.az[i]};
    return kWeighted ? mul(a, isw) : a;
  };

  ActiveSet s;
  V3 y = v;
  V3 x = v;
  if (kWeighted) x = toV3(p.target);
  int iterations = 0;
  // The largest score at x. Active rows score 0 (their weight is parked), so with every row active
  // there is nothing to pass over; whether the active rows hold is activeViolated()'s test, below.
  auto rescore = [&] {
    return s.k == n ? 0.0
                    : Kernels::scorePass(p, weight, n4, Eigen::Vector3d(x.x, x.y, x.z), score);
  };

  if (warm != nullptr && warm->size >= 1 && warm->size <= 3) {
    bool ok = true;
    for (int i = 0; i < warm->size && ok; ++i) {
      const int r = warm->rows[i];
      ok = r >= 0 && r < n;
      for (int j = 0; j < i && ok; ++j) ok = warm->rows[j] != r;
    }
    if (ok) {
      for (int i = 0; i < warm->size; ++i) {
        const int r = warm->rows[i];
        s.row[i] = r;
        s.n[i] = normal(r);
        s.b[i] = p.b[r];
        s.nn[i] = sq(s.n[i]);
        s.saved_weight[i] = weight[r];
      }
      s.k = warm->size;
      factorise(s);
      if (s.k == 2) {
        ok = sq(s.line.c) > kWarmDependenceTolSq * s.nn[0] * s.nn[1];
      } else if (s.k == 3) {
        ok = s.vertex.det * s.vertex.det > kWarmDependenceTolSq * s.nn[0] * s.nn[1] * s.nn[2];
      }
      if (ok) {
        for (int i = 0; i < s.k; ++i) weight[s.row[i]] = 0.0;
        y = project(s, v);
        iterations += settleMultipliers(s, v, y, weight);
        if (s.k > 0) {
          x = toX(y);
          max_score = rescore();
        }
      } else {
        s = ActiveSet();
      }
    }
  }

  QpStatus status = QpStatus::kOptimal;
  bool done = false;
  if (s.k == 0) {
    // Cold start (or a warm start whose rows were all dropped, leaving x = u): with nothing
    // active the most violated row at u is added outright. Peeled from the loop below, whose
    // branches then see k ≥ 1 in all but rare cases.
    if (iterations >= settings.max_iterations) {
      status = QpStatus::kIterationLimit;
      done = true;
    } else {
      const int row = first_row;
      const V3 np = normal(row);
      appendActive(s, row, np, sq(np), p.b[row], weight);
      y = project(s, v);
      s.lam[0] = std::max(s.lam[0], 0.0);
      ++iterations;
      x = toX(y);
      max_score = rescore();
    }
  }
  // Whether an active row is violated by more than thr·‖a‖ at x. Active rows are left out of
  // the score (their weight is parked in the active set) because the projection makes them tight;
  // but with ‖u‖ ≫ |b| its closed form loses b to rounding (found by fuzz_qp: u_z = 1e50 against
  // 2z ≤ −4 gave z = 0).
  auto activeViolated = [&](double thr) {
    for (int i = 0; i < s.k; ++i) {
      const int r = s.row[i];
      const double v = p.ax[r] * x.x + p.ay[r] * x.y + p.az[r] * x.z - p.b[r];
      const double nn = p.ax[r] * p.ax[r] + p.ay[r] * p.ay[r] + p.az[r] * p.az[r];
      const double w = ScalarKernels::weightOf(nn);
      if (v > 0.0 && (v * w) * v > thr * thr * (nn * w)) return true;
    }
    return false;
  };
  bool refined = false;
  bool active_rows_hold = false;  // activeViolated() was false at the final x
  while (!done) {
    const double thr = tol + kRoundingAllowance * maxAbs(x);
    const int row = selectRow<Kernels>(p, weight, score, n, x, thr, max_score);
    if (row < 0) {
      if (refined) break;
      active_rows_hold = !activeViolated(thr);
      if (active_rows_hold) break;
      // Iterative refinement, once: re-project the (now small) iterate onto the active rows'
      // affine hull, which recovers b to rounding of ‖y‖; projections compose, so the
      // multipliers add. The other rows are then tested again.
      refined = true;
      const double lam[3] = {s.lam[0], s.lam[1], s.lam[2]};
      y = project(s, y);
      for (int i = 0; i < 3; ++i) s.lam[i] += lam[i];
      x = toX(y);
      max_score = rescore();
      continue;
    }
    if (iterations >= settings.max_iterations) {
      status = QpStatus::kIterationLimit;
      break;
    }
    const V3 np = normal(row);
    const double bp = p.b[row];
    const double nnp = sq(np);
    // The common case inline: a full step along a primal direction. Everything else (a blocking
    // row, no primal direction, three rows already active) takes the general step.
    if (tryFullStep(s, row, np, bp, nnp, v, y, weight)) {
      iterations += 1 + settleMultipliers(s, v, y, weight);
    } else {
      status = generalStep(s, row, np, bp, nnp, v, y, weight, settings.max_iterations, iterations);
    }
    x = toX(y);
    if (status != QpStatus::kOptimal) break;
    max_score = rescore();
  }

  if (status == QpStatus::kOptimal && !active_rows_hold &&
      activeViolated(tol + kRoundingAllowance * maxAbs(x))) {
    status = QpStatus::kIterationLimit;  // beyond what double precision resolves: flagged
  }
  // The limit is tested before each addition, but the rows an addition drops (a blocked step, a
  // multiplier settling below zero, a warm start's rows) are counted after it: a solve that
  // needed more changes than allowed is never reported optimal.
  if (status == QpStatus::kOptimal && iterations > settings.max_iterations) {
    status = QpStatus::kIterationLimit;
  }

  // sol is the only object returned, so it is built in place (a copy would reload its byte-wide
  // row stores with wide loads, which cannot be store-forwarded).
  if (std::isfinite(x.x + x.y + x.z)) {  // Not finite only with magnitudes close to overflow.
    sol.status = status;
    sol.x = Eigen::Vector3d(x.x, x.y, x.z);
    sol.iterations = iterations;
    sol.active.size = s.k;
    for (int i = 0; i < 3; ++i) {
      sol.active.rows[i] = static_cast<std::int8_t>(s.row[i]);
      sol.active.multipliers[i] = s.lam[i];
    }
  }
  return sol;
}

template <typename Kernels>
QpSolution dispatchWeight(const QpProblem& p, const QpSettings& settings, const QpActiveSet* warm) {
  const Eigen::Vector3d& w = p.weight;
  if (w[0] == 1.0 && w[1] == 1.0 && w[2] == 1.0) {
    return solveImpl<false, Kernels>(p, settings, warm);
  }
  return solveImpl<true, Kernels>(p, settings, warm);
}

#if defined(CBF_TELEOP_QP_AVX2)
// The whole solver compiled for AVX2 (flatten inlines the passes, which a function without the
// target cannot inline).
__attribute__((target("avx2"), flatten)) QpSolution solveAvx2(const QpProblem& p,
                                                              const QpSettings& settings,
                                                              const QpActiveSet* warm) {
  return dispatchWeight<Avx2Kernels>(p, settings, warm);
}
#endif

}  // namespace

const char* toString(QpStatus status) {
  switch (status) {
    case QpStatus::kOptimal:
      return "optimal";
    case QpStatus::kRelaxed:
      return "relaxed";
    case QpStatus::kInfeasible:
      return "infeasible";
    case QpStatus::kIterationLimit:
      return "iteration_limit";
    case QpStatus::kInvalidInput:
      return "invalid_input";
  }
  return "unknown";
}

bool QpProblem::addRow(const Eigen::Vector3d& a, double b_) {
  if (num_rows < 0 || num_rows >= kQpMaxRows) return false;
  ax[num_rows] = a[0];
  ay[num_rows] = a[1];
  az[num_rows] = a[2];
  b[num_rows] = b_;
  ++num_rows;
  return true;
}

QpSolution solveQp(const QpProblem& problem, const QpSettings& settings, const QpActiveSet* warm) {
  const Eigen::Vector3d& u = problem.target;
  const Eigen::Vector3d& w = problem.weight;
  const double tol = settings.feasibility_tolerance;
  // Accumulated without short-circuits: one branch for the scalars (the rows are checked in the
  // solver's first pass).
  unsigned valid = problem.num_rows >= 0;
  valid &= problem.num_rows <= kQpMaxRows;
  for (int j = 0; j < 3; ++j) {
    valid &= std::abs(u[j]) <= kMaxMagnitude;  // false for NaN and ±∞ too
    valid &= w[j] >= kMinWeight;
    valid &= w[j] <= kMaxWeight;
  }
  valid &= tol >= 0.0;
  valid &= tol < kInf;
  if (!valid) return QpSolution();
#if defined(CBF_TELEOP_QP_AVX2)
  static const bool avx2 = cpuHasAvx2();
  if (avx2) return solveAvx2(problem, settings, warm);
#endif
#if defined(CBF_TELEOP_QP_SSE2)
  return dispatchWeight<Sse2Kernels>(problem, settings, warm);
#else
  return dispatchWeight<ScalarKernels>(problem, settings, warm);
#endif
}

QpSolution solveQpRelaxed(const QpProblem& problem, int num_hard_rows, const QpSettings& settings,
                          const QpActiveSet* warm) {
  if (num_hard_rows < 0 || num_hard_rows > problem.num_rows ||
      !(settings.relaxation_tolerance > 0.0 && settings.relaxation_tolerance < kInf)) {
    return QpSolution();
  }
  QpSolution sol = solveQp(problem, settings, warm);
  if (sol.status != QpStatus::kInfeasible) return sol;

  QpProblem relaxed = problem;
  relaxed.num_rows = num_hard_rows;
  const QpSolution hard = solveQp(relaxed, settings, nullptr);
  if (hard.status != QpStatus::kOptimal) return hard;  // Infeasible (or iteration limit).
  relaxed.num_rows = problem.num_rows;

  // Upper bracket: the hard-only minimiser satisfies every soft row relaxed by its largest
  // normalised violation there. If the solver disagrees (the hard rows hold only to the
  // feasibility tolerance), the bracket is widened until it agrees.
  double norm[kQpMaxRows];
  double hi = 0.0;
  for (int i = num_hard_rows; i < problem.num_rows; ++i) {
    norm[i] = std::sqrt(problem.ax[i] * problem.ax[i] + problem.ay[i] * problem.ay[i] +
                        problem.az[i] * problem.az[i]);
    const double viol = problem.ax[i] * hard.x[0] + problem.ay[i] * hard.x[1] +
                        problem.az[i] * hard.x[2] - problem.b[i];
    hi = std::max(hi, viol / norm[i]);
  }
  auto solveAt = [&](double s, const QpActiveSet* start) {
    for (int i = num_hard_rows; i < problem.num_rows; ++i) {
      relaxed.b[i] = problem.b[i] + s * norm[i];
    }
    return solveQp(relaxed, settings, start);
  };
  QpSolution best;
  double lo = 0.0;
  hi += settings.relaxation_tolerance;
  for (int attempt = 0;; ++attempt) {
    best = solveAt(hi, &hard.active);
    if (best.status == QpStatus::kOptimal) break;
    if (best.status != QpStatus::kInfeasible || attempt == 60) return best;
    lo = hi;
    hi = 2.0 * hi + settings.relaxation_tolerance;
  }
  // Bisection keeps hi feasible, so the result is rounded up by construction.
  while (hi - lo > settings.relaxation_tolerance) {
    const double mid = 0.5 * (lo + hi);
    if (mid <= lo || mid >= hi) break;
    const QpSolution trial = solveAt(mid, &best.active);
    if (trial.status == QpStatus::kOptimal) {
      hi = mid;
      best = trial;
    } else if (trial.status == QpStatus::kInfeasible) {
      lo = mid;
    } else {
      return trial;
    }
  }
  best.status = QpStatus::kRelaxed;
  best.relaxation = hi;
  return best;
}

}  // namespace cbf_teleop
