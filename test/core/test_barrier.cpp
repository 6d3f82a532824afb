// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
#include "cbf_teleop/core/barrier.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdlib>
#include <functional>
#include <limits>
#include <new>
#include <random>
#include <string>
#include <vector>

// Counts heap allocations so the test can show evaluateBarrier() and ecbfRow() make none.
namespace {
std::atomic<long> g_allocations{0};

// Out of line so GCC does not pair the inlined malloc/free with new/delete and warn.
__attribute__((noinline)) void* countedAllocate(std::size_t size) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}
__attribute__((noinline)) void countedRelease(void* p) noexcept { std::free(p); }
}  // namespace

void* operator new(std::size_t size) { return countedAllocate(size); }
void operator delete(void* p) noexcept { countedRelease(p); }
void operator delete(void* p, std::size_t) noexcept { countedRelease(p); }

namespace cbf_teleop {
namespace {

constexpr double kPi = 3.14159265358979323846;

// A shape under test plus a sampler of points away from its singularities.
struct Case {
  std::string name;
  Barrier barrier;
  std::function<Eigen::Vector3d(std::mt19937_64&)> sample;
};

Eigen::Vector3d uniformIn(std::mt19937_64& rng, double lo, double hi) {
  std::uniform_real_distribution<double> d(lo, hi);
  return Eigen::Vector3d(d(rng), d(rng), d(rng));
}

Eigen::Vector3d randomUnit(std::mt19937_64& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  Eigen::Vector3d v;
  do {
    v = Eigen::Vector3d(n(rng), n(rng), n(rng));
  } while (v.norm() < 1e-3);
  return v.normalized();
}

struct SuperEllipsoidSpec {
  Eigen::Vector3d center;
  Eigen::Vector3d axes;
  double r;
  double n;
};

std::vector<SuperEllipsoidSpec> superEllipsoidSpecs() {
  return {
      {Eigen::Vector3d(0.0, 0.0, 0.0), Eigen::Vector3d(1.0, 1.0, 1.0), 2.0, 2.0},
      {Eigen::Vector3d(0.3, -0.2, 0.8), Eigen::Vector3d(1.0, 2.0, 4.0), 4.0, 4.0},
      {Eigen::Vector3d(-1.0, 0.5, 0.2), Eigen::Vector3d(0.5, 0.3, 0.8), 3.0, 5.0},
      {Eigen::Vector3d(0.2, 0.1, -0.4), Eigen::Vector3d(0.4, 0.7, 0.25), 6.0, 4.0},
      {Eigen::Vector3d(2.0, -1.0, 1.0), Eigen::Vector3d(1.25, 2.25, 4.25), 4.0, 4.0},
      {Eigen::Vector3d(0.0, 0.0, 1.0), Eigen::Vector3d(2.0, 0.6, 1.0), 2.0, 2.0},
      {Eigen::Vector3d(0.5, 0.5, 0.5), Eigen::Vector3d(0.8, 0.8, 0.5), 2.5, 3.5},
      // n = 2 < r: C² except on the z axis through the centre (see barrier.h).
      {Eigen::Vector3d(-0.3, 0.0, 0.6), Eigen::Vector3d(0.7, 0.9, 0.6), 4.0, 2.0},
  };
}

std::string specName(const SuperEllipsoidSpec& s) {
  return "super-ellipsoid a,b,c=" + std::to_string(s.axes.x()) + "," + std::to_string(s.axes.y()) +
         "," + std::to_string(s.axes.z()) + " r=" + std::to_string(s.r) +
         " n=" + std::to_string(s.n);
}

// Every shape, with points sampled at 0.3..3 times the shape's size from its centre and, for
// the super-ellipsoid, off the coordinate planes through its centre (|x|^r is only C² there).
std::vector<Case> allCases() {
  std::vector<Case> cases;
  for (int k = 0; k < 4; ++k) {
    std::mt19937_64 rng(500 + k);
    const Eigen::Vector3d normal = randomUnit(rng) * (0.5 + k);  // Not unit on purpose.
    const double offset = 0.3 * k - 0.4;
    cases.push_back({"half-space " + std::to_string(k), Barrier::halfSpace(normal, offset),
                     [](std::mt19937_64& g) { return uniformIn(g, -3.0, 3.0); }});
  }
  for (bool keep_out : {false, true}) {
    const Eigen::Vector3d c(0.4, -0.3, 1.1);
    const double radius = 0.8;
    cases.push_back({std::string("sphere ") + (keep_out ? "keep-out" : "keep-in"),
                     Barrier::sphere(c, radius, keep_out), [c](std::mt19937_64& g) {
                       return Eigen::Vector3d(
                           c + randomUnit(g) * std::uniform_real_distribution<double>(0.2, 2.5)(g));
                     }});
    cases.push_back({std::string("cylinder ") + (keep_out ? "keep-out" : "keep-in"),
                     Barrier::verticalCylinder(c, radius, keep_out), [c](std::mt19937_64& g) {
                       Eigen::Vector3d p = c + randomUnit(g) * 2.0;
                       p.z() = std::uniform_real_distribution<double>(-3.0, 3.0)(g);
                       return p;
                     }});
  }
  for (const SuperEllipsoidSpec& s : superEllipsoidSpecs()) {
    cases.push_back(
        {specName(s), Barrier::superEllipsoid(s.center, s.axes, s.r, s.n), [s](std::mt19937_64& g) {
           Eigen::Vector3d q;
           do {
             q = randomUnit(g) * std::uniform_real_distribution<double>(0.3, 3.0)(g);
           } while (q.cwiseAbs().minCoeff() < 0.02);
           return Eigen::Vector3d(s.center + q.cwiseProduct(s.axes));
         }});
  }
  return cases;
}

double h(const Barrier& b, const Eigen::Vector3d& p) { return evaluateBarrier(b, p).h; }

TEST(Barrier, DerivativesMatchCentralFiniteDifferences) {
  const double step = 1e-5;
  int checked = 0;
  for (const Case& c : allCases()) {
    std::mt19937_64 rng(1234);
    for (int k = 0; k < 300; ++k) {
      const Eigen::Vector3d p = c.sample(rng);
      const BarrierValue v = evaluateBarrier(c.barrier, p);
      ASSERT_TRUE(std::isfinite(v.h) && v.gradient.allFinite() && v.hessian.allFinite()) << c.name;
      Eigen::Vector3d grad_fd;
      Eigen::Matrix3d hess_fd;
      for (int i = 0; i < 3; ++i) {
        const Eigen::Vector3d e = step * Eigen::Vector3d::Unit(i);
        grad_fd(i) = (h(c.barrier, p + e) - h(c.barrier, p - e)) / (2.0 * step);
        hess_fd.col(i) = (evaluateBarrier(c.barrier, p + e).gradient -
                          evaluateBarrier(c.barrier, p - e).gradient) /
                         (2.0 * step);
      }
      // Relative 1e-6, with a floor of 1 (in 1 and 1/m) so zero derivatives are held to 1e-6.
      EXPECT_LE((grad_fd - v.gradient).norm(), 1e-6 * std::max(1.0, v.gradient.norm()))
          << c.name << " at " << p.transpose() << "\nanalytic " << v.gradient.transpose()
          << "\nfinite difference " << grad_fd.transpose();
      EXPECT_LE((hess_fd - v.hessian).norm(), 1e-6 * std::max(1.0, v.hessian.norm()))
          << c.name << " at " << p.transpose() << "\nanalytic\n"
          << v.hessian << "\nfinite difference\n"
          << hess_fd;
      EXPECT_EQ((v.hessian - v.hessian.transpose()).cwiseAbs().maxCoeff(), 0.0) << c.name;
      ++checked;
    }
  }
  EXPECT_EQ(checked, 300 * static_cast<int>(allCases().size()));
}

// Second differences of h itself, independent of the analytic gradient.
TEST(Barrier, HessianDiagonalMatchesSecondDifferencesOfH) {
  const double step = 1e-4;
  for (const Case& c : allCases()) {
    std::mt19937_64 rng(4321);
    for (int k = 0; k < 100; ++k) {
      const Eigen::Vector3d p = c.sample(rng);
      const BarrierValue v = evaluateBarrier(c.barrier, p);
      for (int i = 0; i < 3; ++i) {
        const Eigen::Vector3d e = step * Eigen::Vector3d::Unit(i);
        const double fd = (h(c.barrier, p + e) - 2.0 * v.h + h(c.barrier, p - e)) / (step * step);
        EXPECT_NEAR(fd, v.hessian(i, i), 1e-4 * std::max(1.0, std::fabs(v.hessian(i, i))))
            << c.name << " axis " << i << " at " << p.transpose();
      }
    }
  }
}

TEST(Barrier, HalfSpaceIsSignedDistance) {
  std::mt19937_64 rng(11);
  for (int k = 0; k < 200; ++k) {
    const Eigen::Vector3d raw = randomUnit(rng) * 3.7;
    const double d = std::uniform_real_distribution<double>(-2.0, 2.0)(rng);
    // Safe where raw·r ≥ d, i.e. n·r ≥ d/‖raw‖ with the unit normal n.
    const Barrier b = Barrier::halfSpace(raw, d);
    const Eigen::Vector3d n = raw.normalized();
    EXPECT_NEAR(b.normal.norm(), 1.0, 1e-15);
    EXPECT_NEAR(b.offset_m, d / 3.7, 1e-15);
    // A point on the plane, then moved along the normal.
    const Eigen::Vector3d tangent = n.unitOrthogonal() * 5.0 * (k % 7 - 3);
    const Eigen::Vector3d on = (d / 3.7) * n + tangent;
    EXPECT_NEAR(raw.dot(on), d, 1e-13);
    BarrierValue v = evaluateBarrier(b, on);
    EXPECT_NEAR(v.h, 0.0, 1e-14);
    EXPECT_NEAR(v.gradient.norm(), 1.0, 1e-15);
    EXPECT_EQ(v.hessian, Eigen::Matrix3d::Zero());
    EXPECT_NEAR(evaluateBarrier(b, on + 0.3 * n).h, 0.3, 1e-14);
    EXPECT_NEAR(evaluateBarrier(b, on - 0.3 * n).h, -0.3, 1e-14);
  }
  // The box floor z ≥ 0.6 and ceiling z ≤ 1.0 of eq. (14).
  const Barrier floor = Barrier::halfSpace(Eigen::Vector3d::UnitZ(), 0.6);
  const Barrier ceiling = Barrier::halfSpace(-Eigen::Vector3d::UnitZ(), -1.0);
  EXPECT_NEAR(h(floor, Eigen::Vector3d(0, 0, 0.8)), 0.2, 1e-15);
  EXPECT_NEAR(h(ceiling, Eigen::Vector3d(0, 0, 0.8)), 0.2, 1e-15);
  EXPECT_LT(h(ceiling, Eigen::Vector3d(0, 0, 1.1)), 0.0);
}

TEST(Barrier, SphereAndCylinderZeroSetUnitGradientAndSign) {
  const Eigen::Vector3d c(0.4, -0.3, 1.1);
  const double radius = 0.8;
  std::mt19937_64 rng(12);
  for (bool keep_out : {false, true}) {
    const Barrier sphere = Barrier::sphere(c, radius, keep_out);
    const Barrier cylinder = Barrier::verticalCylinder(c, radius, keep_out);
    const double inside_sign = keep_out ? -1.0 : 1.0;
    for (int k = 0; k < 300; ++k) {
      const Eigen::Vector3d dir = randomUnit(rng);
      BarrierValue v = evaluateBarrier(sphere, c + radius * dir);
      EXPECT_NEAR(v.h, 0.0, 1e-15);
      EXPECT_NEAR(v.gradient.norm(), 1.0, 1e-14);
      EXPECT_NEAR(v.gradient.dot(dir), keep_out ? 1.0 : -1.0, 1e-14);  // Into the safe side.
      EXPECT_GT(inside_sign * h(sphere, c + 0.5 * radius * dir), 0.0);
      EXPECT_LT(inside_sign * h(sphere, c + 1.5 * radius * dir), 0.0);

      Eigen::Vector3d horizontal(dir.x(), dir.y(), 0.0);
      if (horizontal.norm() < 1e-3) continue;
      horizontal.normalize();
      const double z = std::uniform_real_distribution<double>(-5.0, 5.0)(rng);
      const Eigen::Vector3d on = c + radius * horizontal + Eigen::Vector3d(0, 0, z - c.z());
      v = evaluateBarrier(cylinder, on);
      EXPECT_NEAR(v.h, 0.0, 1e-15);
      EXPECT_NEAR(v.gradient.norm(), 1.0, 1e-14);
      EXPECT_EQ(v.gradient.z(), 0.0);
      EXPECT_GT(inside_sign * h(cylinder, on - 0.5 * radius * horizontal), 0.0);
      EXPECT_LT(inside_sign * h(cylinder, on + 0.5 * radius * horizontal), 0.0);
    }
    // Keep-in never exceeds the clearance; keep-out exceeds it by exactly clearance²/(2R).
    for (double rho : {0.1, 0.5, 0.79, 0.81, 1.2, 3.0}) {
      const Eigen::Vector3d p = c + rho * Eigen::Vector3d(0.6, 0.0, 0.8);
      const double clearance = keep_out ? rho - radius : radius - rho;
      const double value = h(sphere, p);
      if (keep_out) {
        EXPECT_NEAR(value - clearance, clearance * clearance / (2.0 * radius), 1e-14);
      } else {
        EXPECT_LE(value, clearance + 1e-15);
      }
    }
  }
  // Eq. (17)'s tube 0.6 ≤ ρ ≤ 0.8: safe in between, unsafe on either side, any height.
  const Barrier inner = Barrier::verticalCylinder(Eigen::Vector3d::Zero(), 0.6, true);
  const Barrier outer = Barrier::verticalCylinder(Eigen::Vector3d::Zero(), 0.8, false);
  const Eigen::Vector3d mid(0.0, 0.7, 12.0);
  EXPECT_GT(h(inner, mid), 0.0);
  EXPECT_GT(h(outer, mid), 0.0);
  EXPECT_LT(h(inner, Eigen::Vector3d(0.5, 0.0, 0.0)), 0.0);
  EXPECT_LT(h(outer, Eigen::Vector3d(0.0, -0.9, 0.0)), 0.0);
  // On the axis: finite, gradient zero, Hessian ±I/R in x, y.
  const BarrierValue axis = evaluateBarrier(inner, Eigen::Vector3d(0.0, 0.0, 3.0));
  EXPECT_NEAR(axis.h, -0.3, 1e-15);
  EXPECT_EQ(axis.gradient, Eigen::Vector3d::Zero());
}

// Scaled coordinates s = D⁻¹(x − c): the point of the zero set in direction ω.
Eigen::Vector3d superEllipsoidSurfacePoint(const SuperEllipsoidSpec& s, const Eigen::Vector3d& w) {
  const Eigen::Vector3d u = w.cwiseQuotient(s.axes);
  const double f =
      std::pow(std::pow(std::fabs(u.x()), s.r) + std::pow(std::fabs(u.y()), s.r), s.n / s.r) +
      std::pow(std::fabs(u.z()), s.n);
  return s.center + w / std::pow(f, 1.0 / s.n);
}

TEST(Barrier, SuperEllipsoidZeroSetSignAndGradientBound) {
  std::mt19937_64 rng(13);
  for (const SuperEllipsoidSpec& s : superEllipsoidSpecs()) {
    const Barrier b = Barrier::superEllipsoid(s.center, s.axes, s.r, s.n);
    const double ell = s.axes.minCoeff();
    for (int k = 0; k < 500; ++k) {
      const Eigen::Vector3d dir = randomUnit(rng);
      const Eigen::Vector3d on = superEllipsoidSurfacePoint(s, dir);
      const BarrierValue v = evaluateBarrier(b, on);
      EXPECT_NEAR(v.h, 0.0, 1e-14) << specName(s);
      // 1-Lipschitz: ‖∇h‖ ≤ 1 on the zero set and everywhere else.
      EXPECT_LE(v.gradient.norm(), 1.0 + 1e-12) << specName(s);
      EXPECT_GT(v.gradient.dot(dir), 0.0) << specName(s);  // Points out of the obstacle.
      const Eigen::Vector3d radial = on - s.center;
      EXPECT_LT(h(b, s.center + 0.9 * radial), 0.0) << specName(s);
      EXPECT_GT(h(b, s.center + 1.1 * radial), 0.0) << specName(s);
      const Eigen::Vector3d anywhere =
          s.center + randomUnit(rng) * 4.0 * s.axes.maxCoeff() *
                         std::uniform_real_distribution<double>(1e-6, 1.0)(rng);
      EXPECT_LE(evaluateBarrier(b, anywhere).gradient.norm(), 1.0 + 1e-12) << specName(s);
    }
    // Where the zero set crosses each axis, ‖∇h‖ = ℓ/semi-axis: 1 at the nearest face(s).
    for (int i = 0; i < 3; ++i) {
      for (double side : {-1.0, 1.0}) {
        const Eigen::Vector3d face = s.center + side * s.axes(i) * Eigen::Vector3d::Unit(i);
        const BarrierValue v = evaluateBarrier(b, face);
        EXPECT_NEAR(v.h, 0.0, 1e-15) << specName(s);
        EXPECT_NEAR(v.gradient.norm(), ell / s.axes(i), 1e-14) << specName(s);
        EXPECT_NEAR(v.gradient(i), side * ell / s.axes(i), 1e-14) << specName(s);
        if (s.axes(i) == ell) {
          EXPECT_GE(v.gradient.norm(), 1.0 - 1e-14) << specName(s);
          // h is the exact clearance outward along the shortest semi-axis.
          const Eigen::Vector3d out = face + side * 0.37 * Eigen::Vector3d::Unit(i);
          EXPECT_NEAR(h(b, out), 0.37, 1e-14) << specName(s);
        }
      }
    }
  }
}

// Distance from p to the zero set: the best of a dense direction grid, refined by a pattern
// search on the two direction angles. Any surface point gives an upper bound; the refinement
// brings it to the true minimum within ~1e-9 m.
double distanceToSuperEllipsoid(const SuperEllipsoidSpec& s, const Eigen::Vector3d& p) {
  auto surface = [&](double az, double el) {
    return superEllipsoidSurfacePoint(
        s, Eigen::Vector3d(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el)));
  };
  auto dist = [&](double az, double el) { return (surface(az, el) - p).norm(); };
  double best = std::numeric_limits<double>::infinity(), best_az = 0.0, best_el = 0.0;
  const int n_az = 96, n_el = 48;
  for (int i = 0; i < n_az; ++i) {
    for (int j = 0; j <= n_el; ++j) {
      const double az = 2.0 * kPi * i / n_az, el = -kPi / 2 + kPi * j / n_el;
      const double d = dist(az, el);
      if (d < best) best = d, best_az = az, best_el = el;
    }
  }
  for (double step = kPi / n_el; step > 1e-11; step *= 0.5) {
    bool improved = true;
    while (improved) {
      improved = false;
      for (const auto& [daz, del] : {std::pair<double, double>{1, 0},
                                     {-1, 0},
                                     {0, 1},
                                     {0, -1},
                                     {1, 1},
                                     {1, -1},
                                     {-1, 1},
                                     {-1, -1}}) {
        const double d = dist(best_az + daz * step, best_el + del * step);
        if (d < best) {
          best = d, best_az += daz * step, best_el += del * step;
          improved = true;
        }
      }
    }
  }
  return best;
}

// h ≤ Euclidean clearance outside the obstacle (the claim in barrier.h; it follows from
// ‖∇h‖ ≤ 1). Tested for r = n and r ≠ n.
TEST(Barrier, SuperEllipsoidNeverExceedsTheEuclideanClearance) {
  std::mt19937_64 rng(14);
  for (const SuperEllipsoidSpec& s : superEllipsoidSpecs()) {
    const Barrier b = Barrier::superEllipsoid(s.center, s.axes, s.r, s.n);
    double tightest = -std::numeric_limits<double>::infinity();
    for (int k = 0; k < 60; ++k) {
      const Eigen::Vector3d on = superEllipsoidSurfacePoint(s, randomUnit(rng));
      const Eigen::Vector3d normal = evaluateBarrier(b, on).gradient.normalized();
      const double out = std::uniform_real_distribution<double>(0.01, 2.0)(rng);
      const Eigen::Vector3d p = on + out * normal;
      // Moving out along the normal of a convex body, the start stays the nearest point: the
      // clearance is `out`, which the independent search must reproduce.
      const double d = distanceToSuperEllipsoid(s, p);
      EXPECT_NEAR(d, out, 1e-7) << specName(s);
      const double value = h(b, p);
      ASSERT_GT(value, 0.0) << specName(s);
      EXPECT_LE(value, d + 1e-9) << specName(s) << " at " << p.transpose();
      tightest = std::max(tightest, value / d);
    }
    EXPECT_LE(tightest, 1.0 + 1e-9) << specName(s);
  }
}

TEST(Barrier, SuperEllipsoidCentreGuardAndAxisPoints) {
  for (const SuperEllipsoidSpec& s : superEllipsoidSpecs()) {
    const Barrier b = Barrier::superEllipsoid(s.center, s.axes, s.r, s.n);
    const double ell = s.axes.minCoeff();
    for (const Eigen::Vector3d& offset :
         {Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(5e-10, -5e-10, 1e-10),
          Eigen::Vector3d(1e-300, 0, 0)}) {
      const BarrierValue v = evaluateBarrier(b, s.center + offset);
      EXPECT_EQ(v.h, -ell) << specName(s);
      EXPECT_EQ(v.gradient, Eigen::Vector3d::Zero()) << specName(s);
      EXPECT_EQ(v.hessian, Eigen::Matrix3d::Zero()) << specName(s);
    }
    // Just outside the guard, on the axes and in between: finite, and h close to −ℓ.
    for (const Eigen::Vector3d& offset :
         {Eigen::Vector3d(2e-9, 0, 0), Eigen::Vector3d(0, 0, 2e-9), Eigen::Vector3d(0, 1e-7, 0),
          Eigen::Vector3d(1e-8, -1e-8, 1e-8), Eigen::Vector3d(1e-120, 1e-9, 3e-9)}) {
      const BarrierValue v = evaluateBarrier(b, s.center + offset);
      EXPECT_TRUE(std::isfinite(v.h) && v.gradient.allFinite() && v.hessian.allFinite())
          << specName(s) << " offset " << offset.transpose();
      EXPECT_NEAR(v.h, -ell, 1e-6) << specName(s);
    }
    // Points on the z axis and on the coordinate planes, far away and near: finite.
    for (double z : {-7.0, -1.3, 0.4, 2.0, 1e6}) {
      for (const Eigen::Vector3d& offset :
           {Eigen::Vector3d(0, 0, z), Eigen::Vector3d(z, 0, 0), Eigen::Vector3d(0, z, 0),
            Eigen::Vector3d(z, z, 0), Eigen::Vector3d(1e-200, 0, z)}) {
        const BarrierValue v = evaluateBarrier(b, s.center + offset);
        EXPECT_TRUE(std::isfinite(v.h) && v.gradient.allFinite() && v.hessian.allFinite())
            << specName(s) << " offset " << offset.transpose();
      }
    }
  }
}

// For n > 2 the Hessian tends to its on-axis value as a point approaches the z axis; r = n = 2
// is the ellipsoid, smooth everywhere.
TEST(Barrier, SuperEllipsoidHessianIsContinuousAtTheZAxis) {
  for (const SuperEllipsoidSpec& s : superEllipsoidSpecs()) {
    if (s.n == 2.0 && s.r != 2.0) continue;  // Not C² on the axis (documented in barrier.h).
    const Barrier b = Barrier::superEllipsoid(s.center, s.axes, s.r, s.n);
    const Eigen::Vector3d on_axis = s.center + Eigen::Vector3d(0, 0, 1.7 * s.axes.z());
    const BarrierValue a = evaluateBarrier(b, on_axis);
    for (double eps : {1e-4, 1e-6}) {
      const BarrierValue near = evaluateBarrier(b, on_axis + Eigen::Vector3d(eps, -eps, 0));
      EXPECT_LT((near.hessian - a.hessian).norm(), 1e-2 * std::max(1.0, a.hessian.norm()))
          << specName(s) << " eps " << eps;
      EXPECT_LT((near.gradient - a.gradient).norm(), 1e-3) << specName(s);
    }
  }
}

TEST(Barrier, PaperObstacleUsesMetresAndIsLargestInsideTheObstacle) {
  // Eq. (20)'s shape (a, b, c) = (1, 2, 4), r = n = 4, here with the 0.25 m clearance added to
  // the semi-axes.
  const Barrier b =
      Barrier::superEllipsoid(Eigen::Vector3d::Zero(), Eigen::Vector3d(1.25, 2.25, 4.25), 4.0, 4.0);
  EXPECT_NEAR(h(b, Eigen::Vector3d(1.25 + 0.1, 0, 0)), 0.1, 1e-14);
  EXPECT_NEAR(h(b, Eigen::Vector3d(0, 2.25 + 0.1, 0)), 0.1 * 1.25 / 2.25, 1e-14);
  EXPECT_EQ(h(b, Eigen::Vector3d(0, 0, 0)), -1.25);
  EXPECT_LT(h(b, Eigen::Vector3d(1.0, 1.5, 2.0)), 0.0);
}

TEST(EcbfGains, PolesGiveTheGainsAndBack) {
  std::mt19937_64 rng(15);
  std::uniform_real_distribution<double> pole(0.1, 20.0);
  for (int k = 0; k < 500; ++k) {
    const double p1 = pole(rng), p2 = (k % 5 == 0) ? p1 : pole(rng);
    const EcbfGains g = gainsFromPoles(p1, p2);
    EXPECT_DOUBLE_EQ(g.k1_per_s, p1 + p2);
    EXPECT_DOUBLE_EQ(g.k0_per_s2, p1 * p2);
    // −p1 and −p2 are roots of s² + k1·s + k0 ...
    const double scale = g.k1_per_s * g.k1_per_s + g.k0_per_s2;
    for (double root : {-p1, -p2}) {
      EXPECT_NEAR(root * root + g.k1_per_s * root + g.k0_per_s2, 0.0, 1e-14 * scale);
    }
    // ... and the only ones: the quadratic formula gives back both, real and negative. A double
    // root is sensitive to rounding (√eps), distinct roots are not.
    const double disc = g.k1_per_s * g.k1_per_s - 4.0 * g.k0_per_s2;
    const double tol = p1 == p2 ? 1e-7 * p1 : 1e-9 * std::max(p1, p2);
    EXPECT_GE(disc, -tol * tol);
    const double half_width = 0.5 * std::sqrt(std::max(0.0, disc));
    EXPECT_NEAR(-0.5 * g.k1_per_s - half_width, -std::max(p1, p2), tol);
    EXPECT_NEAR(-0.5 * g.k1_per_s + half_width, -std::min(p1, p2), tol);
    EXPECT_LT(-0.5 * g.k1_per_s + half_width, 0.0);
  }
}

TEST(EcbfRow, MatchesAHandComputation) {
  BarrierValue value;
  value.h = 0.2;
  value.gradient = Eigen::Vector3d(0.6, 0.0, -0.8);
  value.hessian << 2.0, 0.5, 0.0,  //
      0.5, -1.0, 0.0,              //
      0.0, 0.0, 3.0;
  const Eigen::Vector3d v(1.0, 2.0, -0.5);
  const EcbfGains gains = gainsFromPoles(1.0, 3.0);  // k1 = 4, k0 = 3.
  const EcbfRow row = ecbfRow(value, v, gains);
  EXPECT_EQ(row.a, Eigen::Vector3d(-0.6, 0.0, 0.8));
  EXPECT_DOUBLE_EQ(row.h, 0.2);
  // ḣ = 0.6·1 − 0.8·(−0.5) = 1.0.
  EXPECT_DOUBLE_EQ(row.h_dot, 1.0);
  // vᵀHv = 2·1 + 2·0.5·1·2 − 1·4 + 3·0.25 = 2 + 2 − 4 + 0.75 = 0.75;
  // b = 0.75 + 4·1.0 + 3·0.2 = 5.35.
  EXPECT_DOUBLE_EQ(row.b, 5.35);
}

// Along r(t) = r₀ + v₀t + ½ût² with û on the row's boundary (a·û = b), the quantity
// ḧ + k₁ḣ + k₀h at t = 0 must vanish; ḣ and ḧ from central differences of h(r(t)).
TEST(EcbfRow, BoundaryInputZeroesTheEcbfExpressionAlongATrajectory) {
  const double dt = 1e-3;
  int checked = 0;
  for (const Case& c : allCases()) {
    std::mt19937_64 rng(16);
    for (int k = 0; k < 40; ++k) {
      const Eigen::Vector3d r0 = c.sample(rng);
      const Eigen::Vector3d v0 = uniformIn(rng, -1.5, 1.5);
      const Eigen::Vector3d u_free = uniformIn(rng, -5.0, 5.0);
      const EcbfGains gains = gainsFromPoles(std::uniform_real_distribution<double>(0.5, 4.0)(rng),
                                             std::uniform_real_distribution<double>(0.5, 8.0)(rng));
      const BarrierValue value = evaluateBarrier(c.barrier, r0);
      const EcbfRow row = ecbfRow(value, v0, gains);
      if (row.a.norm() < 1e-3) continue;
      // Project an arbitrary acceleration onto the boundary a·û = b.
      const Eigen::Vector3d u = u_free + (row.b - row.a.dot(u_free)) * row.a / row.a.squaredNorm();
      ASSERT_NEAR(row.a.dot(u), row.b, 1e-12 * std::max(1.0, std::fabs(row.b)));
      auto hAt = [&](double t) { return h(c.barrier, r0 + v0 * t + 0.5 * u * t * t); };
      // Central differences at steps dt and dt/2, Richardson-extrapolated: O(dt⁴) truncation,
      // so the step can be large enough for rounding (eps·h/dt²) to stay near 1e-9.
      const double h0 = hAt(0.0);
      auto firstDifference = [&](double step) { return (hAt(step) - hAt(-step)) / (2.0 * step); };
      auto secondDifference = [&](double step) {
        return (hAt(step) - 2.0 * h0 + hAt(-step)) / (step * step);
      };
      const double h_dot = (4.0 * firstDifference(0.5 * dt) - firstDifference(dt)) / 3.0;
      const double h_ddot = (4.0 * secondDifference(0.5 * dt) - secondDifference(dt)) / 3.0;
      const double ecbf = h_ddot + gains.k1_per_s * h_dot + gains.k0_per_s2 * h0;
      const double scale = std::fabs(h_ddot) + gains.k1_per_s * std::fabs(h_dot) +
                           gains.k0_per_s2 * std::fabs(h0) + 1.0;
      EXPECT_NEAR(ecbf, 0.0, 1e-7 * scale) << c.name << " at " << r0.transpose();
      EXPECT_NEAR(h_dot, row.h_dot, 1e-7 * std::max(1.0, std::fabs(row.h_dot))) << c.name;
      // Pushing harder into the barrier (a·û > b) makes it negative, backing off positive.
      const Eigen::Vector3d push = u + 0.5 * row.a / row.a.norm();
      auto hPush = [&](double t) { return h(c.barrier, r0 + v0 * t + 0.5 * push * t * t); };
      const double push_ddot = (hPush(dt) - 2.0 * h0 + hPush(-dt)) / (dt * dt);  // Sign only.
      EXPECT_LT(push_ddot + gains.k1_per_s * h_dot + gains.k0_per_s2 * h0, 0.0) << c.name;
      ++checked;
    }
  }
  EXPECT_GT(checked, 500);
}

TEST(Barrier, EvaluationAndRowsDoNotAllocate) {
  const std::vector<Case> cases = allCases();
  std::vector<Eigen::Vector3d> points;
  std::mt19937_64 rng(17);
  for (int k = 0; k < 100; ++k) points.push_back(uniformIn(rng, -3.0, 3.0));
  const EcbfGains gains = gainsFromPoles(1.5, 8.0);
  double sink = 0.0;
  const long before = g_allocations.load();
  for (const Case& c : cases) {
    for (const Eigen::Vector3d& p : points) {
      const BarrierValue v = evaluateBarrier(c.barrier, p);
      sink += ecbfRow(v, p, gains).b;
    }
  }
  const long after = g_allocations.load();
  EXPECT_EQ(after - before, 0);
  EXPECT_TRUE(std::isfinite(sink));
}

TEST(Barrier, FactoriesSetTheShape) {
  EXPECT_EQ(Barrier::halfSpace(Eigen::Vector3d::UnitX(), 0.0).shape, BarrierShape::kHalfSpace);
  EXPECT_EQ(Barrier::sphere(Eigen::Vector3d::Zero(), 1.0, true).shape, BarrierShape::kSphere);
  EXPECT_TRUE(Barrier::sphere(Eigen::Vector3d::Zero(), 1.0, true).keep_out);
  EXPECT_EQ(Barrier::verticalCylinder(Eigen::Vector3d::Zero(), 1.0, false).shape,
            BarrierShape::kVerticalCylinder);
  const Barrier se =
      Barrier::superEllipsoid(Eigen::Vector3d(1, 2, 3), Eigen::Vector3d(1, 2, 4), 3.0, 5.0);
  EXPECT_EQ(se.shape, BarrierShape::kSuperEllipsoid);
  EXPECT_EQ(se.exponent_r, 3.0);
  EXPECT_EQ(se.exponent_n, 5.0);
  // A zero normal does not produce NaN.
  const Barrier degenerate = Barrier::halfSpace(Eigen::Vector3d::Zero(), 0.5);
  EXPECT_EQ(evaluateBarrier(degenerate, Eigen::Vector3d(1, 2, 3)).h, -0.5);
}

// ---------------------------------------------------------------------------------------------
// The braking barrier (BrakingGains): the braking curve and what its row asks for.
// ---------------------------------------------------------------------------------------------

const BrakingGains kBraking{3.4, 3.0, 2.0};  // a_b [m/s²], k [1/s], α [1/s]

TEST(BrakingBarrier, CurveIsZeroAtTheWallWithSlopeKAndContinuouslyDifferentiable) {
  double slope = 0.0;
  EXPECT_EQ(brakingSpeed(kBraking, 0.0, &slope), 0.0);
  EXPECT_EQ(slope, kBraking.wall_gain_per_s);
  const double e = 1e-7;
  double slope_in = 0.0, slope_out = 0.0;
  const double in = brakingSpeed(kBraking, e, &slope_in);
  const double out = brakingSpeed(kBraking, -e, &slope_out);
  EXPECT_NEAR(in / e, kBraking.wall_gain_per_s, 1e-5);
  EXPECT_NEAR(out / -e, kBraking.wall_gain_per_s, 1e-12);
  EXPECT_NEAR(slope_in, slope_out, 1e-5);
  // Far from the wall: the speed from which a_b stops within h, less the offset v₀ = a_b/k.
  const double v0 = kBraking.braking_mps2 / kBraking.wall_gain_per_s;
  EXPECT_NEAR(brakingSpeed(kBraking, 1.0, nullptr), std::sqrt(2.0 * 3.4 + v0 * v0) - v0, 1e-12);
}

TEST(BrakingBarrier, OnTheCurveAFlatWallAsksForLessThanTheBrakingBudget) {
  // Flying at v_max(h) straight at the x_max face of the box: the row −∇hᵀû ≤ b needs braking
  // ∇hᵀû ≥ −b along the inward normal; on the curve that is < a_b, and tends to a_b far away.
  const Barrier wall = Barrier::halfSpace(-Eigen::Vector3d::UnitX(), -1.0);
  double worst = 0.0;
  for (double h = 1e-4; h < 200.0; h *= 1.2) {
    const Eigen::Vector3d r(1.0 - h, 0.0, 0.8);
    const double v_n = brakingSpeed(kBraking, h, nullptr);
    const EcbfRow row =
        brakingRow(evaluateBarrier(wall, r), Eigen::Vector3d(v_n, 0.0, 0.0), kBraking);
    const double demand = -row.b;  // along ∇h = −x: braking of û_x ≤ −demand
    EXPECT_LT(demand, kBraking.braking_mps2) << "h " << h;
    EXPECT_GT(demand, 0.0) << "h " << h;
    worst = std::max(worst, demand);
  }
  EXPECT_GT(worst, 0.95 * kBraking.braking_mps2);  // far away the bound is nearly used
}

TEST(BrakingBarrier, InsideTheCurveItAsksForLessAndOutsideTheSetForAReturn) {
  const Barrier wall = Barrier::halfSpace(-Eigen::Vector3d::UnitX(), -1.0);
  // At rest 0.1 m inside: no braking needed (b > 0, the row allows moving towards the wall).
  EXPECT_GT(brakingRow(evaluateBarrier(wall, {0.9, 0, 0.8}), Eigen::Vector3d::Zero(), kBraking).b,
            0.0);
  // At rest 2 cm outside: it asks for acceleration back inside, α·k·|h| = 0.12 m/s².
  const EcbfRow out =
      brakingRow(evaluateBarrier(wall, {1.02, 0, 0.8}), Eigen::Vector3d::Zero(), kBraking);
  EXPECT_NEAR(-out.b, kBraking.rate_per_s * kBraking.wall_gain_per_s * 0.02, 1e-12);
}

TEST(BrakingBarrier, AtTheCurvedWallSpeedLimitTheTubeAsksForNoMoreThanTheTilt) {
  // Keep-in cylinder R = 0.8 m: flying tangentially at the derived limit while closing on the
  // wall on the braking curve, the radial acceleration asked for is braking + v²/R ≤ a_max.
  const double a_max = 9.81 * std::tan(30.0 * kPi / 180.0);
  const double radius = 0.8;
  const double v_t = curvedWallSpeedLimit(a_max, kBraking.braking_mps2, radius);
  EXPECT_NEAR(v_t * v_t / radius, a_max - kBraking.braking_mps2, 1e-12);
  const Barrier outer = Barrier::verticalCylinder(Eigen::Vector3d::Zero(), radius, false);
  for (double h = 1e-3; h < 0.1; h *= 1.5) {
    // h = (R² − ρ²)/(2R) ⇒ ρ = √(R² − 2Rh); position on +x, inward normal −x.
    const double rho = std::sqrt(radius * radius - 2.0 * radius * h);
    const BarrierValue value = evaluateBarrier(outer, {rho, 0.0, 0.8});
    const double v_n = brakingSpeed(kBraking, h, nullptr) / value.gradient.norm();
    const EcbfRow row = brakingRow(value, Eigen::Vector3d(v_n, v_t, 0.0), kBraking);
    // The row in terms of û_x: (−∇h)ₓ·û_x ≤ b with (−∇h)ₓ = ρ/R.
    const double radial_demand = -row.b / (rho / radius);
    EXPECT_LE(radial_demand, a_max + 1e-9) << "h " << h;
  }
}

TEST(BrakingBarrier, RowMakesNoAllocation) {
  const Barrier wall = Barrier::halfSpace(Eigen::Vector3d::UnitX(), -1.0);
  const long before = g_allocations.load();
  const EcbfRow row = brakingRow(evaluateBarrier(wall, {0.5, 0.2, 0.8}), {1, 0, 0}, kBraking);
  EXPECT_EQ(g_allocations.load(), before);
  EXPECT_TRUE(std::isfinite(row.b));
}

}  // namespace
}  // namespace cbf_teleop
