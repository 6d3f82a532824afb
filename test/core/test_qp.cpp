// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
//
// Tests of the active-set QP (src/core/qp.cpp) against the brute-force reference in
// qp_reference.h on seeded random families of instances, plus targeted cases: degenerate rows,
// invalid input, warm starts, iteration limits, the relaxation policy and allocation freedom.
#include "cbf_teleop/core/qp.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <atomic>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <functional>
#include <limits>
#include <new>
#include <random>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "../../bench/qp_instances.h"
#include "qp_reference.h"

// Counts heap allocations while g_count_allocations is set (QpNoAllocation test).
namespace {
std::atomic<bool> g_count_allocations{false};
std::atomic<long> g_allocations{0};
}  // namespace

void* operator new(std::size_t size) {
  if (g_count_allocations.load(std::memory_order_relaxed)) ++g_allocations;
  if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}
__attribute__((noinline)) void operator delete(void* p) noexcept { std::free(p); }
__attribute__((noinline)) void operator delete(void* p, std::size_t) noexcept { std::free(p); }

namespace cbf_teleop {
namespace {

using Eigen::Vector3d;
using qp_reference::checkKkt;
using qp_reference::problemScale;
using qp_reference::referenceSolve;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kPi = 3.14159265358979323846;
// Agreement demanded of x (relative to problemScale()) and of the KKT conditions.
constexpr double kXTol = 1e-9;
constexpr double kKktTol = 1e-9;
// The reference's relative KKT residual below which an instance is feasible for sure, and above
// which it is infeasible for sure. In between (rows that meet only within ~1e-10, which the
// solver's default tolerance of 1e-12 may call either way) both answers are accepted, provided an
// "optimal" one passes the KKT check; such instances must stay rare.
constexpr double kSurelyFeasible = 1e-11;
constexpr double kSurelyInfeasible = 1e-9;

// Seeded random numbers (never clock-seeded). The distributions are written out so that the
// instances do not depend on the standard library's distribution algorithms.
class Rng {
 public:
  explicit Rng(std::uint64_t seed) : gen_(seed) {}
  double uniform() { return static_cast<double>(gen_() >> 11) * 0x1.0p-53; }
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
  int integer(int lo, int hi) {  // inclusive
    return lo + static_cast<int>(gen_() % static_cast<std::uint64_t>(hi - lo + 1));
  }
  bool chance(double p) { return uniform() < p; }
  double normal() {
    const double u1 = 1.0 - uniform();
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * kPi * uniform());
  }
  Vector3d normalVector() { return Vector3d(normal(), normal(), normal()); }
  Vector3d unitVector() {
    for (;;) {
      const Vector3d v = normalVector();
      if (v.norm() > 1e-3) return v.normalized();
    }
  }
  double logUniform(double lo_exp, double hi_exp) {
    return std::pow(10.0, uniform(lo_exp, hi_exp));
  }
  std::mt19937_64& engine() { return gen_; }

 private:
  std::mt19937_64 gen_;
};

enum class Expect { kUnknown, kFeasible, kInfeasible };

struct Instance {
  QpProblem problem;
  Expect expect = Expect::kUnknown;
  bool has_solution = false;  ///< `solution` is the exact minimiser by construction.
  Vector3d solution = Vector3d::Zero();
  /// Agreement demanded of x, relative to the problem's scale. Rows at an angle θ fix their
  /// intersection only to (rounding error)/θ, so two correct double-precision solvers can differ
  /// by ~ε/θ: nearDependent() widens this to 64ε/θ_min.
  double x_tol = kXTol;
  /// Let the reference visit every active set (see referenceSolve()).
  bool exhaustive_reference = false;
};

void addRow(QpProblem& p, const Vector3d& a, double b) { ASSERT_TRUE(p.addRow(a, b)); }

Vector3d rowOf(const QpProblem& p, int i) { return Vector3d(p.ax[i], p.ay[i], p.az[i]); }

void setRow(QpProblem& p, int i, const Vector3d& a, double b) {
  p.ax[i] = a[0];
  p.ay[i] = a[1];
  p.az[i] = a[2];
  p.b[i] = b;
}

// Mostly 1..12 rows, some 20 and 32 (the reference enumerates O(n³) subsets).
int drawRows(Rng& rng) {
  const double c = rng.uniform();
  if (c < 0.04) return 32;
  if (c < 0.10) return 20;
  return rng.integer(1, 12);
}

Vector3d drawWeight(Rng& rng) {
  return Vector3d(rng.logUniform(-2, 2), rng.logUniform(-2, 2), rng.logUniform(-2, 2));
}

void shuffleRows(Instance& inst, Rng& rng) {
  QpProblem& p = inst.problem;
  for (int i = p.num_rows - 1; i > 0; --i) {
    const int j = rng.integer(0, i);
    const Vector3d ai = rowOf(p, i), aj = rowOf(p, j);
    const double bi = p.b[i], bj = p.b[j];
    setRow(p, i, aj, bj);
    setRow(p, j, ai, bi);
  }
}

// Multiplies every row (a_i, b_i) by 10^U(lo, hi): the same feasible set, so the same minimiser.
void scaleRows(Instance& inst, Rng& rng, double lo_exp, double hi_exp) {
  QpProblem& p = inst.problem;
  for (int i = 0; i < p.num_rows; ++i) {
    const double s = rng.logUniform(lo_exp, hi_exp);
    setRow(p, i, s * rowOf(p, i), s * p.b[i]);
  }
}

// ----- Generators ---------------------------------------------------------------------------

// Random half-spaces around u, each violated or not.
Instance randomRows(Rng& rng, int n) {
  Instance inst;
  const double r = rng.logUniform(-1, 1);
  inst.problem.target = r * rng.normalVector();
  for (int i = 0; i < n; ++i) {
    const Vector3d a = rng.normalVector();
    addRow(inst.problem, a, a.dot(inst.problem.target) + rng.normal() * a.norm() * r);
  }
  return inst;
}

// Half-spaces that all contain a point q with margin: feasible.
Instance containingPolytope(Rng& rng, int n) {
  Instance inst;
  const double r = rng.logUniform(-1, 1);
  const Vector3d q = r * rng.normalVector();
  inst.problem.target = q + 3.0 * r * rng.normalVector();
  for (int i = 0; i < n; ++i) {
    const Vector3d a = rng.normalVector();
    addRow(inst.problem, a, a.dot(q) + rng.uniform(0.05, 1.0) * a.norm() * r);
  }
  inst.expect = Expect::kFeasible;
  return inst;
}

// m rows active at a chosen x* with positive multipliers, the others inactive (some of them
// weakly active: tight at x* with λ = 0). x* is the minimiser by construction (KKT).
Instance exactActive(Rng& rng, int n, int m, const Vector3d& weight) {
  m = std::min(m, n);
  Instance inst;
  QpProblem& p = inst.problem;
  p.weight = weight;
  const double r = rng.logUniform(-1, 1);
  const Vector3d x_star = r * rng.normalVector();
  Vector3d normals[3];
  for (;;) {
    for (int k = 0; k < m; ++k) normals[k] = rng.logUniform(-0.5, 0.5) * rng.unitVector();
    double quality = 1.0;  // |det| of the unit normals: well away from dependent.
    if (m == 2) quality = normals[0].normalized().cross(normals[1].normalized()).norm();
    if (m == 3) {
      quality = std::abs(
          normals[0].normalized().dot(normals[1].normalized().cross(normals[2].normalized())));
    }
    if (quality > 0.1) break;
  }
  Vector3d grad = Vector3d::Zero();
  for (int k = 0; k < m; ++k) {
    grad += rng.uniform(0.1, 2.0) * r * normals[k];
    addRow(p, normals[k], normals[k].dot(x_star));
  }
  p.target = x_star + grad.cwiseQuotient(weight);
  const bool weakly = rng.chance(0.3);
  for (int i = m; i < n; ++i) {
    const Vector3d a = rng.normalVector();
    const double slack = (weakly && rng.chance(0.3)) ? 0.0 : rng.uniform(0.01, 1.0) * r;
    addRow(p, a, a.dot(x_star) + slack * a.norm());
  }
  inst.expect = Expect::kFeasible;
  inst.has_solution = true;
  inst.solution = x_star;
  shuffleRows(inst, rng);
  return inst;
}

Instance feasibleBase(Rng& rng, int n) {
  if (rng.chance(0.5)) return containingPolytope(rng, n);
  return exactActive(rng, n, rng.integer(0, 3), Vector3d::Ones());
}

// Exact copies of some rows.
Instance duplicates(Rng& rng, int n) {
  const int base_rows = std::max(1, n / 2 + rng.integer(0, n / 2));
  Instance inst = feasibleBase(rng, base_rows);
  QpProblem& p = inst.problem;
  while (p.num_rows < n) {
    const int i = rng.integer(0, p.num_rows - 1);
    addRow(p, rowOf(p, i), p.b[i]);
  }
  shuffleRows(inst, rng);
  return inst;
}

// Positive multiples of rows, either the same plane or shifted (a shift outwards keeps the
// minimiser; one inwards makes the copy the binding row).
Instance parallel(Rng& rng, int n) {
  const int base_rows = std::max(1, n / 2 + rng.integer(0, n / 2));
  Instance inst = feasibleBase(rng, base_rows);
  QpProblem& p = inst.problem;
  const double r = problemScale(p);
  while (p.num_rows < n) {
    const int i = rng.integer(0, p.num_rows - 1);
    const double c = rng.logUniform(-1, 1);
    double shift = 0.0;
    if (rng.chance(0.5)) {
      shift = rng.uniform(-0.3, 0.3) * r;
      if (shift < 0.0) inst.has_solution = false;
    }
    const Vector3d a = c * rowOf(p, i);
    addRow(p, a, c * p.b[i] + shift * a.norm());
  }
  if (!inst.has_solution) inst.expect = Expect::kUnknown;
  shuffleRows(inst, rng);
  return inst;
}

// Anti-parallel pairs a ≤ …, −c a ≤ … of width w (w < 0: empty), with random rows.
Instance slabs(Rng& rng, int n) {
  Instance inst;
  QpProblem& p = inst.problem;
  const double r = rng.logUniform(-1, 1);
  p.target = r * rng.normalVector();
  bool empty = false;
  const int pairs = std::max(1, rng.integer(1, std::max(1, n / 2)));
  for (int k = 0; k < pairs && p.num_rows + 2 <= n; ++k) {
    const Vector3d a = rng.normalVector();
    const Vector3d centre = r * rng.normalVector();
    double width = r * rng.uniform(-0.5, 1.0);
    if (rng.chance(0.1)) width = 0.0;  // a plane
    if (width < 0.0 && width > -1e-6 * r) width = 0.0;
    empty |= width < 0.0;
    const double c = rng.logUniform(-1, 1);
    addRow(p, a, a.dot(centre) + 0.5 * width * a.norm());
    addRow(p, -c * a, -c * a.dot(centre) + 0.5 * width * c * a.norm());
  }
  while (p.num_rows < n) {
    const Vector3d a = rng.normalVector();
    addRow(p, a, a.dot(p.target) + rng.normal() * a.norm() * r);
  }
  if (empty) inst.expect = Expect::kInfeasible;
  shuffleRows(inst, rng);
  return inst;
}

// m ≥ 4 planes through one apex q (a pyramid opening downwards in a random frame); u above it,
// so the minimiser is the apex, an edge or a face. Remaining rows are inactive at q.
Instance apex(Rng& rng, int n) {
  Instance inst;
  QpProblem& p = inst.problem;
  const double r = rng.logUniform(-1, 1);
  const Vector3d q = r * rng.normalVector();
  const Eigen::Matrix3d frame =
      Eigen::AngleAxisd(rng.uniform(0, 2 * kPi), rng.unitVector()).toRotationMatrix();
  const int m = std::min(n, rng.integer(4, 6));
  const double h = rng.uniform(0.2, 2.0);
  for (int k = 0; k < m; ++k) {
    const double phi = 2 * kPi * (k + rng.uniform(-0.2, 0.2)) / m;
    const Vector3d a = rng.logUniform(-1, 1) * frame * Vector3d(std::cos(phi), std::sin(phi), h);
    addRow(p, a, a.dot(q));
  }
  const double lateral = rng.chance(0.5) ? 0.0 : rng.uniform(0.0, 2.0);
  const Vector3d dir(lateral * rng.normal(), lateral * rng.normal(), 1.0);
  p.target = q + r * rng.uniform(0.1, 3.0) * (frame * dir);
  if (rng.chance(0.3) && p.num_rows < n) addRow(p, rowOf(p, 0), p.b[0]);
  while (p.num_rows < n) {
    const Vector3d a = rng.normalVector();
    addRow(p, a, a.dot(q) + rng.uniform(0.01, 1.0) * r * a.norm());
  }
  inst.expect = Expect::kFeasible;
  if (lateral == 0.0 && m >= 3) {
    // u − q = s·frame·e_z lies in the cone of the normals (all have a positive e_z part and the
    // lateral parts surround the axis), so the apex is the minimiser.
    inst.has_solution = true;
    inst.solution = q;
  }
  shuffleRows(inst, rng);
  return inst;
}

// Rows perturbed by a relative 1e-8…1e-3 from existing rows, through a common point of the
// original plane or offset.
Instance nearDependent(Rng& rng, int n) {
  const int base_rows = std::max(1, n / 2 + rng.integer(0, n / 2));
  Instance inst = feasibleBase(rng, base_rows);
  inst.has_solution = false;
  inst.expect = Expect::kUnknown;
  QpProblem& p = inst.problem;
  const double r = problemScale(p);
  while (p.num_rows < n) {
    const int i = rng.integer(0, p.num_rows - 1);
    const Vector3d a0 = rowOf(p, i);
    const double eps = rng.logUniform(-8, -3);
    inst.x_tol = std::max(inst.x_tol, 64.0 * std::numeric_limits<double>::epsilon() / eps);
    inst.exhaustive_reference = true;
    const Vector3d a = a0 + eps * a0.norm() * rng.unitVector();
    double b;
    if (rng.chance(0.5)) {
      // Through the point of plane i closest to u.
      const Vector3d foot = p.target - (a0.dot(p.target) - p.b[i]) / a0.squaredNorm() * a0;
      b = a.dot(foot);
    } else {
      b = p.b[i] + eps * a0.norm() * r * rng.uniform(-1, 1);
    }
    addRow(p, a, b);
  }
  shuffleRows(inst, rng);
  return inst;
}

// Rows with a positive linear dependency Σ μ_i a_i = 0 and Σ μ_i b_i < 0 (Farkas: no common
// point), plus random rows.
Instance farkasInfeasible(Rng& rng, int n) {
  Instance inst;
  QpProblem& p = inst.problem;
  const double r = rng.logUniform(-1, 1);
  p.target = r * rng.normalVector();
  const int k = std::min(n, rng.integer(2, 4));
  if (k < 2) return randomRows(rng, n);
  Vector3d sum = Vector3d::Zero();
  double bsum = 0.0;
  for (int i = 0; i + 1 < k; ++i) {
    const Vector3d a = rng.normalVector();
    const double mu = rng.uniform(0.2, 2.0);
    const double b = a.dot(p.target) + rng.normal() * r * a.norm();
    sum += mu * a;
    bsum += mu * b;
    addRow(p, a, b);
  }
  if (sum.norm() < 1e-2) return farkasInfeasible(rng, n);
  const Vector3d ak = -sum;
  addRow(p, ak, -bsum - rng.uniform(0.01, 1.0) * r * ak.norm());
  while (p.num_rows < n) {
    const Vector3d a = rng.normalVector();
    addRow(p, a, a.dot(p.target) + rng.normal() * a.norm() * r);
  }
  inst.expect = Expect::kInfeasible;
  shuffleRows(inst, rng);
  return inst;
}

// ----- Comparison against the reference -------------------------------------------------------

struct Report {
  int instances = 0;
  int failures = 0;
  int feasible = 0;
  int infeasible = 0;
  int ambiguous = 0;
  int backward_only = 0;  ///< x off by > 1e-9 but exact for b relaxed by its tiny violations.
  std::string messages;

  void fail(int index, const std::string& what) {
    if (++failures <= 5) messages += "  instance " + std::to_string(index) + ": " + what + "\n";
  }
};

std::string describe(const QpProblem& p, const QpSolution& sol) {
  std::ostringstream os;
  os.precision(17);
  os << "u = " << p.target.transpose() << ", w = " << p.weight.transpose() << ", rows:";
  for (int i = 0; i < p.num_rows; ++i) {
    os << " [" << p.ax[i] << " " << p.ay[i] << " " << p.az[i] << " | " << p.b[i] << "]";
  }
  os << "; solver: " << toString(sol.status) << " x = " << sol.x.transpose()
     << " iterations = " << sol.iterations;
  return os.str();
}

void checkAgainstReference(const Instance& inst, int index, Report& report) {
  const QpProblem& p = inst.problem;
  ++report.instances;
  const QpSolution sol = solveQp(p);
  const qp_reference::ReferenceSolution ref =
      referenceSolve(p, kSurelyInfeasible, inst.exhaustive_reference);
  const double scale = problemScale(p);
  if (!sol.x.allFinite()) return report.fail(index, "non-finite x: " + describe(p, sol));
  if (inst.expect == Expect::kFeasible && !(ref.residual <= kSurelyFeasible)) {
    return report.fail(index, "reference: infeasible, generator: feasible; " + describe(p, sol));
  }
  if (inst.expect == Expect::kInfeasible && ref.feasible) {
    return report.fail(index, "reference: feasible, generator: infeasible; " + describe(p, sol));
  }
  if (ref.feasible && ref.residual > kSurelyFeasible) {
    ++report.ambiguous;
    if (sol.status == QpStatus::kInfeasible) return;
    if (sol.status != QpStatus::kOptimal) {
      return report.fail(index, "ambiguous instance: " + describe(p, sol));
    }
    const ::testing::AssertionResult kkt = checkKkt(p, sol, kKktTol);
    if (!kkt)
      return report.fail(index, std::string("KKT: ") + kkt.message() + "; " + describe(p, sol));
    return;
  }
  if (!ref.feasible) {
    ++report.infeasible;
    if (sol.status != QpStatus::kInfeasible) {
      return report.fail(index, "expected infeasible; " + describe(p, sol));
    }
    return;
  }
  ++report.feasible;
  if (sol.status != QpStatus::kOptimal) {
    return report.fail(index, "expected optimal; " + describe(p, sol));
  }
  const ::testing::AssertionResult kkt = checkKkt(p, sol, kKktTol);
  if (!kkt)
    return report.fail(index, std::string("KKT: ") + kkt.message() + "; " + describe(p, sol));
  const double x_scale = std::max(scale, ref.x.cwiseAbs().maxCoeff());
  const double dx = (sol.x - ref.x).cwiseAbs().maxCoeff();
  const double x_tol = inst.x_tol * x_scale;
  const bool near_constructed =
      !inst.has_solution || (sol.x - inst.solution).cwiseAbs().maxCoeff() <= x_tol;
  if (dx <= x_tol && near_constructed) return;
  // Forward error above 1e-9. Legitimate only if x is the exact minimiser of the problem whose
  // right-hand sides are relaxed by the violations the solver tolerated (≤ its feasibility
  // tolerance): near-degenerate vertices amplify a 1e-13 violation into a larger shift of x.
  QpProblem perturbed = p;
  double max_violation = 0.0;
  for (int i = 0; i < p.num_rows; ++i) {
    const double viol = rowOf(p, i).dot(sol.x) - p.b[i];
    max_violation = std::max(max_violation, viol / rowOf(p, i).norm());
    perturbed.b[i] += std::max(viol, 0.0);
  }
  const qp_reference::ReferenceSolution backward =
      referenceSolve(perturbed, kSurelyInfeasible, inst.exhaustive_reference);
  if (max_violation <= 1e-12 + 1e-13 * x_scale &&
      (sol.x - backward.x).cwiseAbs().maxCoeff() <= x_tol) {
    ++report.backward_only;
    return;
  }
  std::ostringstream os;
  os.precision(17);
  os << "|x − x_ref| = " << dx << ", x_ref = " << ref.x.transpose()
     << (near_constructed ? "" : " (and far from the constructed minimiser)")
     << ", largest tolerated violation " << max_violation << "; " << describe(p, sol);
  report.fail(index, os.str());
}

void runFamily(std::uint64_t seed, int count, const std::function<Instance(Rng&, int)>& make,
               Report& report) {
  Rng rng(seed);
  for (int k = 0; k < count; ++k) {
    const Instance inst = make(rng, drawRows(rng));
    checkAgainstReference(inst, k, report);
  }
}

/// The family of `count` instances from `seed`, expected clean: no failure, and at most one
/// instance in 200 ambiguous or exact only for the backward check. The report is returned for a
/// family's own checks.
Report runCleanFamily(std::uint64_t seed, int count,
                      const std::function<Instance(Rng&, int)>& make) {
  Report report;
  runFamily(seed, count, make, report);
  EXPECT_EQ(report.failures, 0) << report.failures << " of " << report.instances
                                << " instances failed:\n"
                                << report.messages;
  EXPECT_LE(report.ambiguous * 200, report.instances);
  EXPECT_LE(report.backward_only * 200, report.instances);
  return report;
}

TEST(QpRandom, RandomRowsAroundTarget) {
  const Report report = runCleanFamily(0x1001, 15000, randomRows);
  // The family must exercise both outcomes.
  EXPECT_GT(report.feasible, 1000);
  EXPECT_GT(report.infeasible, 1000);
}

TEST(QpRandom, PolytopesContainingAPoint) {
  const Report report = runCleanFamily(0x1002, 15000, containingPolytope);
  EXPECT_EQ(report.feasible, report.instances);
}

TEST(QpRandom, ExactlyZeroToThreeActiveRows) {
  for (int m = 0; m <= 3; ++m) {
    SCOPED_TRACE("m = " + std::to_string(m));
    runCleanFamily(0x1003 + m, 5000,
                   [m](Rng& rng, int n) { return exactActive(rng, n, m, Vector3d::Ones()); });
  }
}

TEST(QpRandom, DuplicateRows) { runCleanFamily(0x1010, 8000, duplicates); }

TEST(QpRandom, ParallelRows) { runCleanFamily(0x1011, 8000, parallel); }

TEST(QpRandom, AntiParallelSlabs) {
  const Report report = runCleanFamily(0x1012, 8000, slabs);
  EXPECT_GT(report.infeasible, 1000);
  EXPECT_GT(report.feasible, 1000);
}

TEST(QpRandom, ManyPlanesThroughOneVertex) { runCleanFamily(0x1013, 8000, apex); }

TEST(QpRandom, NearlyDependentRows) { runCleanFamily(0x1014, 8000, nearDependent); }

TEST(QpRandom, BadlyScaledRows) {
  runCleanFamily(0x1015, 8000, [](Rng& rng, int n) {
    Instance inst;
    switch (rng.integer(0, 4)) {
      case 0:
        inst = randomRows(rng, n);
        break;
      case 1:
        inst = exactActive(rng, n, rng.integer(0, 3), Vector3d::Ones());
        break;
      case 2:
        inst = apex(rng, n);
        break;
      case 3:
        inst = slabs(rng, n);
        break;
      default:
        inst = parallel(rng, n);
        break;
    }
    scaleRows(inst, rng, -3, 3);
    return inst;
  });
}

TEST(QpRandom, NonUnitWeights) {
  runCleanFamily(0x1016, 8000, [](Rng& rng, int n) {
    if (rng.chance(0.5)) return exactActive(rng, n, rng.integer(0, 3), drawWeight(rng));
    Instance inst = rng.chance(0.5) ? randomRows(rng, n) : apex(rng, n);
    inst.problem.weight = drawWeight(rng);
    inst.has_solution = false;
    return inst;
  });
}

TEST(QpRandom, InfeasibleSets) {
  const Report report = runCleanFamily(
      0x1017, 8000, [](Rng& rng, int n) { return farkasInfeasible(rng, std::max(n, 2)); });
  EXPECT_EQ(report.infeasible, report.instances);
}

// ----- Hand-made cases --------------------------------------------------------------------------

QpProblem boxProblem(const Vector3d& target, double half_width) {
  QpProblem p;
  p.target = target;
  for (int j = 0; j < 3; ++j) {
    const Vector3d e = Vector3d::Unit(j);
    p.addRow(e, half_width);
    p.addRow(-e, half_width);
  }
  return p;
}

TEST(QpCases, NoRowsReturnsTarget) {
  QpProblem p;
  p.target = Vector3d(1, -2, 3);
  const QpSolution sol = solveQp(p);
  EXPECT_EQ(sol.status, QpStatus::kOptimal);
  EXPECT_EQ(sol.x, p.target);
  EXPECT_EQ(sol.active.size, 0);
  EXPECT_EQ(sol.iterations, 0);
}

TEST(QpCases, SatisfiedInputPassesBitForBit) {
  QpProblem p = boxProblem(Vector3d(0.1, -0.3, 0.7), 1.0);
  const QpSolution sol = solveQp(p);
  EXPECT_EQ(sol.status, QpStatus::kOptimal);
  EXPECT_EQ(sol.x, p.target);  // Exactly, not approximately.
  EXPECT_EQ(sol.iterations, 0);
}

TEST(QpCases, BoxCorner) {
  const QpProblem p = boxProblem(Vector3d(3, -4, 0.5), 1.0);
  const QpSolution sol = solveQp(p);
  ASSERT_EQ(sol.status, QpStatus::kOptimal);
  EXPECT_NEAR((sol.x - Vector3d(1, -1, 0.5)).norm(), 0.0, 1e-15);
  EXPECT_EQ(sol.active.size, 2);
  // Multipliers of W(x − u) + Σ λ a = 0: λ = 2 (row +x) and 3 (row −y).
  for (int k = 0; k < sol.active.size; ++k) {
    const int r = sol.active.rows[k];
    EXPECT_NEAR(sol.active.multipliers[k], r == 0 ? 2.0 : 3.0, 1e-14) << "row " << r;
  }
  EXPECT_TRUE(checkKkt(p, sol, 1e-12));
}

TEST(QpCases, WeightedMultipliersInProblemScaling) {
  QpProblem p;
  p.target = Vector3d(2, 0, 0);
  p.weight = Vector3d(4, 1, 1);
  p.addRow(Vector3d(1, 1, 0), 0.0);  // x + y ≤ 0
  const QpSolution sol = solveQp(p);
  ASSERT_EQ(sol.status, QpStatus::kOptimal);
  // min 4(x − 2)² + y² s.t. x + y ≤ 0: 4(x − 2) + λ = 0, y + λ = 0, x + y = 0 → λ = 8/5,
  // x = 8/5, y = −8/5.
  EXPECT_NEAR((sol.x - Vector3d(1.6, -1.6, 0)).norm(), 0.0, 1e-15);
  ASSERT_EQ(sol.active.size, 1);
  EXPECT_NEAR(sol.active.multipliers[0], 1.6, 1e-15);
}

TEST(QpCases, EmptySlabIsInfeasible) {
  QpProblem p;
  p.addRow(Vector3d(0, 0, 1), 1.0);    // z ≤ 1
  p.addRow(Vector3d(0, 0, -2), -2.2);  // z ≥ 1.1
  const QpSolution sol = solveQp(p);
  EXPECT_EQ(sol.status, QpStatus::kInfeasible);
  EXPECT_TRUE(sol.x.allFinite());
}

TEST(QpCases, ZeroWidthSlabIsAPlane) {
  QpProblem p;
  p.target = Vector3d(1, 2, 3);
  p.addRow(Vector3d(0, 0, 1), 1.0);
  p.addRow(Vector3d(0, 0, -3), -3.0);
  const QpSolution sol = solveQp(p);
  ASSERT_EQ(sol.status, QpStatus::kOptimal);
  EXPECT_NEAR((sol.x - Vector3d(1, 2, 1)).norm(), 0.0, 1e-15);
}

TEST(QpCases, PyramidApexWithSixPlanesAndDuplicates) {
  for (int m = 4; m <= 6; ++m) {
    QpProblem p;
    const Vector3d q(0.3, -0.2, 0.9);
    p.target = q + Vector3d(0, 0, 2);
    for (int k = 0; k < m; ++k) {
      const double phi = 2 * kPi * k / m;
      const Vector3d a(std::cos(phi), std::sin(phi), 0.5);
      p.addRow(a, a.dot(q));
      p.addRow(a, a.dot(q));  // duplicate
    }
    const QpSolution sol = solveQp(p);
    ASSERT_EQ(sol.status, QpStatus::kOptimal) << "m = " << m;
    EXPECT_NEAR((sol.x - q).norm(), 0.0, 1e-14) << "m = " << m;
    EXPECT_LE(sol.active.size, 3);
    EXPECT_TRUE(checkKkt(p, sol, 1e-12)) << "m = " << m;
  }
}

TEST(QpCases, RowsBeyondNumRowsAreIgnored) {
  Rng rng(0x2001);
  for (int k = 0; k < 200; ++k) {
    Instance inst = randomRows(rng, rng.integer(0, 31));
    const QpSolution clean = solveQp(inst.problem);
    QpProblem dirty = inst.problem;
    for (int i = dirty.num_rows; i < kQpMaxRows; ++i) {
      setRow(dirty, i, Vector3d(kNaN, rng.chance(0.5) ? kInf : 0.0, 1e300), -1e300);
    }
    const QpSolution sol = solveQp(dirty);
    EXPECT_EQ(sol.status, clean.status);
    EXPECT_EQ(sol.x, clean.x);
  }
}

TEST(QpCases, IterationLimitReturnsFiniteIterate) {
  const QpProblem p = boxProblem(Vector3d(3, -4, 5), 1.0);  // needs three additions
  for (int limit = 0; limit < 3; ++limit) {
    QpSettings settings;
    settings.max_iterations = limit;
    const QpSolution sol = solveQp(p, settings);
    EXPECT_EQ(sol.status, QpStatus::kIterationLimit) << "limit " << limit;
    EXPECT_TRUE(sol.x.allFinite());
    EXPECT_LE(sol.iterations, limit);
  }
  QpSettings settings;
  settings.max_iterations = 3;
  EXPECT_EQ(solveQp(p, settings).status, QpStatus::kOptimal);
}

TEST(QpCases, NeverOptimalWithMoreChangesThanTheLimit) {
  // Found by fuzz_qp (test/fuzz/corpus/fuzz_qp/dropped_rows_past_the_limit): the limit was
  // tested before each addition, but the rows that an addition dropped were counted after it, so
  // a solve needing 8 changes came back kOptimal under max_iterations = 7.
  QpProblem found;
  found.target = Vector3d(4.0, 1e50, 4.0);
  found.weight = Vector3d(2.0, 4.0, 4.0);
  setRow(found, 0, Vector3d(2, 4, 4), 4);
  setRow(found, 1, Vector3d(4, 4, 4), -2);
  setRow(found, 2, Vector3d(1, 1, 0.99243271305773129), 0);
  setRow(found, 3, Vector3d(9.9999999999999995e-21, 0.28528271531649807, -3), -4);
  setRow(found, 4, Vector3d(-4, 3, -4), -4);
  setRow(found, 5, Vector3d(8, 16, 16), 4);
  found.num_rows = 6;
  std::vector<QpProblem> problems{found};
  Rng rng(0x2003);
  for (int k = 0; k < 400; ++k) {
    problems.push_back(rng.integer(0, 1) == 0 ? apex(rng, rng.integer(4, 32)).problem
                                              : nearDependent(rng, rng.integer(1, 32)).problem);
  }
  for (std::size_t k = 0; k < problems.size(); ++k) {
    const QpSolution unlimited = solveQp(problems[k]);
    if (unlimited.status != QpStatus::kOptimal) continue;
    // Every limit below what the solve needs: the contract holds (kOptimal => within the limit),
    // and at or above it the answer is the unlimited one.
    for (int limit = 0; limit <= unlimited.iterations + 1; ++limit) {
      QpSettings settings;
      settings.max_iterations = limit;
      const QpSolution sol = solveQp(problems[k], settings);
      if (sol.status == QpStatus::kOptimal) {
        ASSERT_LE(sol.iterations, limit) << "problem " << k << "\n" << describe(problems[k], sol);
      }
      if (limit >= unlimited.iterations) {
        ASSERT_EQ(sol.status, QpStatus::kOptimal) << "problem " << k << " limit " << limit;
        ASSERT_EQ(sol.x, unlimited.x) << "problem " << k << " limit " << limit;
      }
    }
  }
  QpSettings seven;
  seven.max_iterations = 7;
  const QpSolution limited = solveQp(found, seven);
  EXPECT_EQ(limited.status, QpStatus::kIterationLimit);
  EXPECT_TRUE(limited.x.allFinite());
}

TEST(QpCases, DefaultIterationLimitIsNeverReachedOnRandomInstances) {
  Rng rng(0x2002);
  int worst = 0;
  for (int k = 0; k < 20000; ++k) {
    Instance inst;
    switch (rng.integer(0, 3)) {
      case 0:
        inst = randomRows(rng, rng.integer(1, 32));
        break;
      case 1:
        inst = apex(rng, rng.integer(4, 32));
        break;
      case 2:
        inst = nearDependent(rng, rng.integer(1, 32));
        break;
      default:
        inst = slabs(rng, rng.integer(2, 32));
        break;
    }
    const QpSolution sol = solveQp(inst.problem);
    ASSERT_NE(sol.status, QpStatus::kIterationLimit) << describe(inst.problem, sol);
    ASSERT_NE(sol.status, QpStatus::kInvalidInput) << describe(inst.problem, sol);
    worst = std::max(worst, sol.iterations);
  }
  EXPECT_LT(worst, QpSettings().max_iterations / 2);
}

TEST(QpCases, StatusNames) {
  EXPECT_STREQ(toString(QpStatus::kOptimal), "optimal");
  EXPECT_STREQ(toString(QpStatus::kRelaxed), "relaxed");
  EXPECT_STREQ(toString(QpStatus::kInfeasible), "infeasible");
  EXPECT_STREQ(toString(QpStatus::kIterationLimit), "iteration_limit");
  EXPECT_STREQ(toString(QpStatus::kInvalidInput), "invalid_input");
  EXPECT_STREQ(toString(static_cast<QpStatus>(99)), "unknown");
}

// ----- Invalid input ----------------------------------------------------------------------------

void expectInvalid(const QpProblem& p, const std::string& what,
                   const QpSettings& settings = QpSettings()) {
  const QpSolution sol = solveQp(p, settings);
  EXPECT_EQ(sol.status, QpStatus::kInvalidInput) << what;
  EXPECT_EQ(sol.x, Vector3d::Zero()) << what;
  EXPECT_EQ(sol.active.size, 0) << what;
  const QpSolution relaxed = solveQpRelaxed(p, std::min(2, p.num_rows), settings);
  EXPECT_EQ(relaxed.status, QpStatus::kInvalidInput) << what;
  EXPECT_EQ(relaxed.x, Vector3d::Zero()) << what;
}

TEST(QpInvalidInput, NonFiniteNumbersAnywhere) {
  const QpProblem base = boxProblem(Vector3d(2, 0.5, -3), 1.0);
  ASSERT_EQ(solveQp(base).status, QpStatus::kOptimal);
  for (const double bad : {kNaN, kInf, -kInf}) {
    for (int i = 0; i < base.num_rows; ++i) {
      for (int field = 0; field < 4; ++field) {
        QpProblem p = base;
        (field == 0 ? p.ax : field == 1 ? p.ay : field == 2 ? p.az : p.b)[i] = bad;
        expectInvalid(p, "row " + std::to_string(i) + " field " + std::to_string(field));
      }
    }
    for (int j = 0; j < 3; ++j) {
      QpProblem p = base;
      p.target[j] = bad;
      expectInvalid(p, "target " + std::to_string(j));
      p = base;
      p.weight[j] = bad;
      expectInvalid(p, "weight " + std::to_string(j));
    }
  }
}

TEST(QpInvalidInput, TargetOrOffsetAbove1e100) {
  // Found by fuzz_qp (test/fuzz/corpus/fuzz_qp/huge_target_violates_row): u = −1.8e308 violates
  // −x + y − 4z ≤ −4 by 1.8e308, yet came back kOptimal and unchanged, because the violation
  // threshold (64 ε ‖u‖∞)² overflowed to +∞.
  QpProblem p;
  p.target = Vector3d(-std::numeric_limits<double>::max(), -4.0, -4.0);
  setRow(p, 0, Vector3d(-1.0, 1.0, -4.0), -4.0);
  p.num_rows = 1;
  expectInvalid(p, "target -DBL_MAX");
  const QpProblem base = boxProblem(Vector3d(2, 0.5, -3), 1.0);
  for (const double big : {1.01e100, -1e101, 1e300}) {
    for (int j = 0; j < 3; ++j) {
      QpProblem q = base;
      q.target[j] = big;
      expectInvalid(q, "target " + std::to_string(big));
    }
    QpProblem q = base;
    q.b[2] = big;
    expectInvalid(q, "b " + std::to_string(big));
  }
  // The bound itself is valid.
  QpProblem q = base;
  q.target.x() = 1e100;
  q.b[1] = -1e100;
  EXPECT_NE(solveQp(q).status, QpStatus::kInvalidInput);
}

TEST(QpHuge, ActiveRowIsTightEvenWhenTheTargetIsFarAway) {
  // Found by fuzz_qp: with u_z = 1e50 the projection onto 2z ≤ −4 lost b to rounding and
  // returned z = 0, violating the row by 4 with status kOptimal. The final iterate is refined.
  QpProblem p;
  p.target = Vector3d(4.0, 4.0, 1e50);
  p.weight = Vector3d(4.0, 4.0, 4.0);
  setRow(p, 0, Vector3d(0.0, 0.0, 1.0), 2.0);
  setRow(p, 1, Vector3d(0.0, 0.0, 2.0), -4.0);
  p.num_rows = 2;
  for (const bool weighted : {true, false}) {
    if (!weighted) p.weight = Vector3d::Ones();
    const QpSolution sol = solveQp(p);
    ASSERT_EQ(sol.status, QpStatus::kOptimal) << weighted;
    EXPECT_EQ(sol.x, Vector3d(4.0, 4.0, -2.0)) << weighted;
    QpActiveSet warm = sol.active;
    const QpSolution again = solveQp(p, QpSettings(), &warm);
    EXPECT_EQ(again.status, QpStatus::kOptimal) << weighted;
    EXPECT_EQ(again.x, Vector3d(4.0, 4.0, -2.0)) << weighted;
  }
}

TEST(QpTiny, ViolationOfATinyRowIsSeenWhereItsDistanceIs) {
  // Found by fuzz_qp (test/fuzz/corpus/fuzz_qp/tiny_violation_of_a_tiny_row): with tolerance 0,
  // 1e-50 x <= -1e-170 at x = 0 is violated by 1e-170, a distance of 1e-120 from the plane, but
  // the violation's square underflowed to 0 in the row selection and x = 0 came back kOptimal.
  // The tests scale by the row's power-of-two weight before squaring, so what is lost to
  // underflow is a distance below ~1e-162, whatever the row's norm.
  QpSettings exact;
  exact.feasibility_tolerance = 0.0;
  for (const double norm : {1e-50, 1e-30, 1e-10}) {
    for (const double distance : {1e-120, 1e-140, 1e-155}) {
      QpProblem p;
      setRow(p, 0, Vector3d(norm, 0.0, 0.0), -distance * norm);
      p.num_rows = 1;
      const QpSolution sol = solveQp(p, exact);
      ASSERT_EQ(sol.status, QpStatus::kOptimal) << norm << " " << distance;
      // On the plane to rounding (before: x = 0, a distance of `distance` outside it).
      EXPECT_NEAR(sol.x.x(), -distance, 1e-15 * distance) << norm << " " << distance;
      // The same in a weighted problem.
      p.weight = Vector3d(4.0, 0.25, 1.0);
      const QpSolution weighted = solveQp(p, exact);
      ASSERT_EQ(weighted.status, QpStatus::kOptimal) << norm << " " << distance;
      EXPECT_NEAR(weighted.x.x(), -distance, 1e-15 * distance) << norm << " " << distance;
    }
  }
}

TEST(QpInvalidInput, NonPositiveWeightZeroRowAndRowCount) {
  const QpProblem base = boxProblem(Vector3d(2, 0.5, -3), 1.0);
  for (const double w : {0.0, -1.0, -0.0}) {
    QpProblem p = base;
    p.weight[1] = w;
    expectInvalid(p, "weight " + std::to_string(w));
  }
  QpProblem p = base;
  setRow(p, 3, Vector3d::Zero(), 1.0);
  expectInvalid(p, "zero row");
  p = base;
  setRow(p, 3, Vector3d::Zero(), -1.0);
  expectInvalid(p, "zero row with negative b");
  p = base;
  p.num_rows = -1;
  expectInvalid(p, "negative row count");
  p = base;
  p.num_rows = kQpMaxRows + 1;
  expectInvalid(p, "row count above capacity");
  QpSettings settings;
  settings.feasibility_tolerance = kNaN;
  expectInvalid(base, "NaN tolerance", settings);
  settings.feasibility_tolerance = -1.0;
  expectInvalid(base, "negative tolerance", settings);
}

TEST(QpInvalidInput, AddRowRefusesWhenFull) {
  QpProblem p;
  for (int i = 0; i < kQpMaxRows; ++i) EXPECT_TRUE(p.addRow(Vector3d(1, 0, 0), i));
  EXPECT_EQ(p.num_rows, kQpMaxRows);
  EXPECT_FALSE(p.addRow(Vector3d(0, 1, 0), 5.0));
  EXPECT_EQ(p.num_rows, kQpMaxRows);
  EXPECT_EQ(p.ay[kQpMaxRows - 1], 0.0);
  p.clear();
  EXPECT_EQ(p.num_rows, 0);
  EXPECT_TRUE(p.addRow(Vector3d(0, 1, 0), 5.0));
  EXPECT_EQ(p.ay[0], 1.0);
  EXPECT_EQ(p.b[0], 5.0);
}

TEST(QpInvalidInput, RelaxedRejectsBadHardRowCount) {
  const QpProblem p = boxProblem(Vector3d(2, 0.5, -3), 1.0);
  EXPECT_EQ(solveQpRelaxed(p, -1).status, QpStatus::kInvalidInput);
  EXPECT_EQ(solveQpRelaxed(p, p.num_rows + 1).status, QpStatus::kInvalidInput);
  QpSettings settings;
  settings.relaxation_tolerance = 0.0;
  EXPECT_EQ(solveQpRelaxed(p, 6, settings).status, QpStatus::kInvalidInput);
}

// ----- Warm start -----------------------------------------------------------------------------

// A control-loop-like sequence: the rows rotate and breathe slowly, the target sweeps in and out
// of the polytope (which always contains the origin).
struct Sequence {
  std::vector<Vector3d> normals;
  std::vector<double> offsets;
  std::vector<double> phases;
  Vector3d axis;
  Vector3d weight = Vector3d::Ones();

  QpProblem at(double t) const {
    QpProblem p;
    p.weight = weight;
    const Eigen::Matrix3d rot = Eigen::AngleAxisd(0.2 * t, axis).toRotationMatrix();
    for (std::size_t i = 0; i < normals.size(); ++i) {
      p.addRow(rot * normals[i], offsets[i] * (1.0 + 0.1 * std::sin(t + phases[i])));
    }
    p.target = 2.0 * Vector3d(std::sin(0.7 * t), std::sin(1.1 * t + 1.0), std::sin(0.5 * t + 2));
    return p;
  }
};

Sequence makeSequence(Rng& rng, int n, bool weighted) {
  Sequence s;
  for (int i = 0; i < n; ++i) {
    s.normals.push_back(rng.logUniform(-1, 1) * rng.unitVector());
    s.offsets.push_back(rng.uniform(0.5, 1.5) * s.normals.back().norm());
    s.phases.push_back(rng.uniform(0, 2 * kPi));
  }
  s.axis = rng.unitVector();
  if (weighted) s.weight = drawWeight(rng);
  return s;
}

TEST(QpWarmStart, SameAnswersAndFewerIterationsOnSlowlyChangingProblems) {
  Rng rng(0x3001);
  long cold_iterations = 0, warm_iterations = 0;
  int steps = 0, constrained = 0;
  for (const int n : {3, 6, 12, 20, 32}) {
    for (int seq = 0; seq < 20; ++seq) {
      const Sequence s = makeSequence(rng, n, seq % 4 == 3);
      QpActiveSet warm;
      for (int k = 0; k < 300; ++k) {
        const QpProblem p = s.at(0.01 * k);
        const QpSolution cold = solveQp(p);
        const QpSolution hot = solveQp(p, QpSettings(), &warm);
        ASSERT_EQ(cold.status, QpStatus::kOptimal);
        ASSERT_EQ(hot.status, QpStatus::kOptimal) << describe(p, hot);
        ASSERT_LE((hot.x - cold.x).cwiseAbs().maxCoeff(), kXTol * problemScale(p))
            << describe(p, hot);
        ASSERT_TRUE(checkKkt(p, hot, kKktTol)) << describe(p, hot);
        cold_iterations += cold.iterations;
        warm_iterations += hot.iterations;
        constrained += cold.active.size > 0;
        ++steps;
        warm = hot.active;
      }
    }
  }
  EXPECT_GT(constrained, steps / 4);  // The sequences do hit the constraints.
  EXPECT_LE(warm_iterations, cold_iterations);
  // With the active set mostly unchanged from step to step, a warm start saves most additions.
  EXPECT_LT(2 * warm_iterations, cold_iterations)
      << "warm " << warm_iterations << ", cold " << cold_iterations << " over " << steps;
}

TEST(QpWarmStart, ResolvingWithOwnActiveSetTakesNoIterations) {
  Rng rng(0x3002);
  for (int k = 0; k < 2000; ++k) {
    const Instance inst = exactActive(rng, rng.integer(1, 20), rng.integer(1, 3),
                                      rng.chance(0.3) ? drawWeight(rng) : Vector3d::Ones());
    const QpSolution cold = solveQp(inst.problem);
    ASSERT_EQ(cold.status, QpStatus::kOptimal);
    const QpSolution hot = solveQp(inst.problem, QpSettings(), &cold.active);
    ASSERT_EQ(hot.status, QpStatus::kOptimal);
    EXPECT_EQ(hot.iterations, 0) << describe(inst.problem, hot);
    EXPECT_LE((hot.x - cold.x).cwiseAbs().maxCoeff(), 1e-12 * problemScale(inst.problem));
  }
}

TEST(QpWarmStart, InfeasibleStepsInASequence) {
  // A slab that closes and reopens; warm starts across the infeasible steps.
  Rng rng(0x3003);
  int infeasible = 0;
  for (int seq = 0; seq < 20; ++seq) {
    const Sequence s = makeSequence(rng, 8, false);
    const Vector3d a = rng.unitVector();
    QpActiveSet warm;
    for (int k = 0; k < 300; ++k) {
      const double t = 0.02 * k;
      QpProblem p = s.at(t);
      const double width = 0.3 * std::sin(t + seq);
      p.addRow(a, 0.1 + 0.5 * width);
      p.addRow(-a, -0.1 + 0.5 * width);
      const QpSolution cold = solveQp(p);
      const QpSolution hot = solveQp(p, QpSettings(), &warm);
      const bool cold_ok = cold.status == QpStatus::kOptimal;
      ASSERT_EQ(hot.status, cold.status) << describe(p, hot);
      ASSERT_EQ(cold_ok, width >= 0.0) << describe(p, cold);
      ASSERT_TRUE(hot.x.allFinite());
      if (cold_ok) {
        ASSERT_LE((hot.x - cold.x).cwiseAbs().maxCoeff(), kXTol * problemScale(p));
      } else {
        ++infeasible;
      }
      warm = hot.active;
    }
  }
  EXPECT_GT(infeasible, 500);
}

TEST(QpWarmStart, FeasibleTargetIsReturnedBitForBitWhateverTheWarmSet) {
  Rng rng(0x3005);
  for (int k = 0; k < 2000; ++k) {
    const Instance inst = exactActive(rng, rng.integer(1, 20), rng.integer(1, 3), Vector3d::Ones());
    const QpSolution constrained = solveQp(inst.problem);
    ASSERT_EQ(constrained.status, QpStatus::kOptimal);
    ASSERT_GT(constrained.active.size, 0);
    // The same rows with the target moved inside (or onto the boundary, at the minimiser).
    QpProblem p = inst.problem;
    p.target = rng.chance(0.5) ? inst.solution : constrained.x;
    if (rng.chance(0.5)) {
      for (int i = 0; i < p.num_rows; ++i) p.b[i] += 0.01 * rowOf(p, i).norm();
    }
    if (solveQp(p).status != QpStatus::kOptimal || !solveQp(p).x.isApprox(p.target, 1e-12)) {
      continue;  // the (rounded) minimiser may violate a row by an ulp; nothing to check then
    }
    const QpSolution sol = solveQp(p, QpSettings(), &constrained.active);
    ASSERT_EQ(sol.status, QpStatus::kOptimal);
    EXPECT_EQ(sol.x, p.target);  // exactly
    EXPECT_EQ(sol.active.size, 0);
    EXPECT_EQ(sol.iterations, 0);
  }
}

TEST(QpWarmStart, GarbageWarmSetsGiveTheColdAnswer) {
  Rng rng(0x3004);
  for (int k = 0; k < 5000; ++k) {
    Instance inst =
        rng.chance(0.5) ? randomRows(rng, drawRows(rng)) : duplicates(rng, drawRows(rng));
    const QpProblem& p = inst.problem;
    const QpSolution cold = solveQp(p);
    QpActiveSet warm;
    warm.size = rng.integer(-1, 4);
    for (int j = 0; j < 3; ++j) {
      warm.rows[j] = static_cast<std::int8_t>(rng.integer(-2, kQpMaxRows + 2));
      warm.multipliers[j] = rng.normal();
    }
    if (rng.chance(0.3) && p.num_rows > 0) warm.rows[1] = warm.rows[0];  // duplicate index
    const QpSolution hot = solveQp(p, QpSettings(), &warm);
    ASSERT_EQ(hot.status, cold.status) << describe(p, hot);
    ASSERT_TRUE(hot.x.allFinite());
    if (cold.status == QpStatus::kOptimal) {
      ASSERT_LE((hot.x - cold.x).cwiseAbs().maxCoeff(), kXTol * problemScale(p))
          << describe(p, hot);
      ASSERT_TRUE(checkKkt(p, hot, kKktTol));
    }
  }
}

// ----- Relaxation -----------------------------------------------------------------------------

// Hard rows: the input box |x_j| ≤ limit (rows 0..5). Soft rows: random, often jointly infeasible
// with the box or among themselves.
Instance relaxationInstance(Rng& rng, int soft_rows) {
  Instance inst;
  QpProblem& p = inst.problem;
  const double limit = rng.uniform(0.5, 2.0);
  p.target = 2.0 * rng.normalVector();
  for (int j = 0; j < 3; ++j) {
    p.addRow(Vector3d::Unit(j), limit);
    p.addRow(-Vector3d::Unit(j), limit);
  }
  for (int i = 0; i < soft_rows; ++i) {
    const Vector3d a = rng.logUniform(-1, 1) * rng.unitVector();
    // Offsets down to −2 limit‖a‖: many rows cannot be met inside the box.
    addRow(p, a, rng.uniform(-2.0, 1.0) * limit * a.norm());
  }
  if (rng.chance(0.3)) p.weight = drawWeight(rng);
  return inst;
}

QpProblem relaxedCopy(const QpProblem& p, int hard, double s) {
  QpProblem q = p;
  for (int i = hard; i < p.num_rows; ++i) q.b[i] += s * rowOf(p, i).norm();
  return q;
}

TEST(QpRelaxed, FeasibleProblemsMatchSolveQp) {
  Rng rng(0x4001);
  int count = 0;
  for (int k = 0; k < 3000; ++k) {
    const Instance inst = relaxationInstance(rng, rng.integer(0, 8));
    const QpSolution plain = solveQp(inst.problem);
    if (plain.status != QpStatus::kOptimal) continue;
    ++count;
    const QpSolution relaxed = solveQpRelaxed(inst.problem, 6);
    EXPECT_EQ(relaxed.status, QpStatus::kOptimal);
    EXPECT_EQ(relaxed.x, plain.x);
    EXPECT_EQ(relaxed.relaxation, 0.0);
  }
  EXPECT_GT(count, 500);
}

TEST(QpRelaxed, InfeasibleProblemsGetTheLeastUniformRelaxation) {
  Rng rng(0x4002);
  int count = 0;
  for (int k = 0; k < 3000; ++k) {
    const int hard = 6;
    const Instance inst = relaxationInstance(rng, rng.integer(1, 8));
    const QpProblem& p = inst.problem;
    if (solveQp(p).status != QpStatus::kInfeasible) continue;
    ++count;
    const QpSolution sol = solveQpRelaxed(p, hard);
    ASSERT_EQ(sol.status, QpStatus::kRelaxed) << describe(p, sol);
    ASSERT_TRUE(sol.x.allFinite());
    const double s = sol.relaxation;
    ASSERT_GT(s, 0.0);
    // Hard rows hold.
    for (int i = 0; i < hard; ++i) {
      EXPECT_LE(rowOf(p, i).dot(sol.x) - p.b[i], 1e-12 * rowOf(p, i).norm()) << "row " << i;
    }
    // Minimal: infeasible with s − 1e-6, feasible with s.
    EXPECT_FALSE(referenceSolve(relaxedCopy(p, hard, s - 1e-6)).feasible) << describe(p, sol);
    const QpProblem at_s = relaxedCopy(p, hard, s);
    const qp_reference::ReferenceSolution ref = referenceSolve(at_s);
    ASSERT_TRUE(ref.feasible) << describe(p, sol);
    // x is the minimiser of the relaxed problem.
    EXPECT_TRUE(checkKkt(at_s, sol, kKktTol)) << describe(at_s, sol);
    EXPECT_LE((sol.x - ref.x).cwiseAbs().maxCoeff(), 1e-7 * problemScale(at_s))
        << describe(at_s, sol);
  }
  EXPECT_GT(count, 500);
}

TEST(QpRelaxed, AllSoftRowsAndHardRowsInfeasible) {
  // Only soft rows (num_hard_rows = 0): always relaxable.
  QpProblem p;
  p.target = Vector3d(0, 0, 5);
  p.addRow(Vector3d(0, 0, 1), 1.0);    // z ≤ 1
  p.addRow(Vector3d(0, 0, -1), -2.0);  // z ≥ 2
  QpSolution sol = solveQpRelaxed(p, 0);
  ASSERT_EQ(sol.status, QpStatus::kRelaxed);
  EXPECT_NEAR(sol.relaxation, 0.5, 2e-9);
  EXPECT_GE(sol.relaxation, 0.5);
  EXPECT_NEAR(sol.x[2], 1.5, 2e-9);
  EXPECT_NEAR(sol.x[0], 0.0, 1e-12);
  // The same two rows as hard rows: nothing to relax.
  sol = solveQpRelaxed(p, 2);
  EXPECT_EQ(sol.status, QpStatus::kInfeasible);
  EXPECT_TRUE(sol.x.allFinite());
  EXPECT_EQ(sol.relaxation, 0.0);
  // Hard rows infeasible on their own, soft rows fine.
  p.addRow(Vector3d(1, 0, 0), 3.0);
  sol = solveQpRelaxed(p, 2);
  EXPECT_EQ(sol.status, QpStatus::kInfeasible);
  EXPECT_TRUE(sol.x.allFinite());
}

// ----- Benchmark instances (bench/qp_instances.h, also used by external comparisons) ---------

TEST(QpBenchInstances, DeterministicWithTheConstructedMinimiser) {
  for (const int rows : {1, 6, 12, 20, 32}) {
    const auto a = bench::makeQpInstances(rows, 400, 77 + rows);
    const auto b = bench::makeQpInstances(rows, 400, 77 + rows);
    ASSERT_EQ(a.size(), 400u);
    int by_count[4] = {0, 0, 0, 0};
    for (std::size_t i = 0; i < a.size(); ++i) {
      const QpProblem& p = a[i].problem;
      ASSERT_EQ(std::memcmp(static_cast<const void*>(&p), static_cast<const void*>(&b[i].problem),
                            sizeof(QpProblem)),
                0);
      ASSERT_EQ(p.num_rows, rows);
      ASSERT_EQ(a[i].active_rows, std::min<int>(rows, static_cast<int>(i % 4)));
      ++by_count[a[i].active_rows];
      const QpSolution sol = solveQp(p);
      ASSERT_EQ(sol.status, QpStatus::kOptimal);
      EXPECT_LE((sol.x - a[i].solution).cwiseAbs().maxCoeff(), 1e-12 * problemScale(p));
      EXPECT_TRUE(checkKkt(p, sol, 1e-12));
      // The constructed certificate: at least m rows tight at x*; with none (m = 0) x* = u is
      // feasible and returned as is. (Weakly active rows can make the multipliers non-unique,
      // so the solver's positive multipliers need not be exactly m.)
      int tight = 0;
      for (int r = 0; r < rows; ++r) {
        tight += std::abs(rowOf(p, r).dot(a[i].solution) - p.b[r]) <= 1e-12 * rowOf(p, r).norm();
      }
      EXPECT_GE(tight, a[i].active_rows);
      if (a[i].active_rows == 0) {
        EXPECT_EQ(sol.x, p.target);
        EXPECT_EQ(sol.iterations, 0);
      } else {
        EXPECT_GT(sol.active.size, 0);
      }
    }
    if (rows >= 3) {
      for (const int count : by_count) EXPECT_EQ(count, 100);
    }
  }
  // A different seed gives different problems.
  const auto c = bench::makeQpInstances(6, 1, 1);
  const auto d = bench::makeQpInstances(6, 1, 2);
  EXPECT_NE(c[0].problem.target, d[0].problem.target);
}

TEST(QpBenchInstances, SequenceChangesSlowlyAndStaysFeasible) {
  const std::vector<QpProblem> seq = bench::makeQpSequence(12, 2000, 5);
  ASSERT_EQ(seq.size(), 2000u);
  int constrained = 0, changes = 0;
  QpActiveSet previous;
  for (std::size_t k = 0; k < seq.size(); ++k) {
    const QpSolution sol = solveQp(seq[k]);
    ASSERT_EQ(sol.status, QpStatus::kOptimal);
    constrained += sol.active.size > 0;
    if (k > 0) {
      EXPECT_LT((seq[k].target - seq[k - 1].target).norm(), 0.05);
      changes += sol.active.size != previous.size || sol.active.rows != previous.rows;
    }
    previous = sol.active;
  }
  EXPECT_GT(constrained, 200);
  EXPECT_GT(changes, 10);
  EXPECT_LT(changes, 400);
}

// ----- Allocation freedom ---------------------------------------------------------------------

TEST(QpNoAllocation, SolvesDoNotTouchTheHeap) {
  Rng rng(0x5001);
  std::vector<Instance> instances;
  for (int k = 0; k < 500; ++k) instances.push_back(randomRows(rng, drawRows(rng)));
  for (int k = 0; k < 100; ++k) instances.push_back(relaxationInstance(rng, 6));
  long solved = 0;
  g_allocations = 0;
  g_count_allocations = true;
  QpActiveSet warm;
  for (const Instance& inst : instances) {
    const QpSolution a = solveQp(inst.problem, QpSettings(), &warm);
    const QpSolution b = solveQpRelaxed(inst.problem, std::min(6, inst.problem.num_rows));
    warm = a.active;
    solved += a.iterations + b.iterations;
  }
  g_count_allocations = false;
  EXPECT_EQ(g_allocations.load(), 0);
  EXPECT_GT(solved, 0);
  // The counter works.
  g_count_allocations = true;
  auto* probe = new std::vector<int>(3);
  g_count_allocations = false;
  delete probe;
  EXPECT_GT(g_allocations.load(), 0);
}

}  // namespace
}  // namespace cbf_teleop
