// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
// libFuzzer target: solveQp() and solveQpRelaxed() on arbitrary problems (random, degenerate,
// NaN/Inf/huge, invalid warm starts and settings, the same problem in other units). Whatever the
// input, the solvers must return
// a status from the enum with a finite x, respect the iteration limit, and keep kOptimal's
// postcondition (every row satisfied within the documented tolerance). A violation aborts.
#include <fuzzer/FuzzedDataProvider.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <limits>

#include "cbf_teleop/core/qp.h"

namespace {

using cbf_teleop::kQpMaxRows;
using cbf_teleop::QpActiveSet;
using cbf_teleop::QpProblem;
using cbf_teleop::QpSettings;
using cbf_teleop::QpSolution;
using cbf_teleop::QpStatus;

const char* g_call = "";

void fail(const char* what) {
  std::fprintf(stderr, "fuzz_qp: %s: %s\n", g_call, what);
  std::abort();
}

/// A number of one of the kinds that break solvers: small integers (exact degeneracies:
/// duplicated, parallel, coincident rows), ordinary values, any bit pattern (huge, tiny,
/// subnormal), and the specials.
double number(FuzzedDataProvider& data) {
  switch (data.ConsumeIntegralInRange<int>(0, 7)) {
    case 0:
      return data.ConsumeIntegralInRange<int>(-4, 4);
    case 1:
      return data.ConsumeFloatingPointInRange<double>(-10.0, 10.0);
    case 2:
      return data.ConsumeFloatingPoint<double>();
    case 3: {
      const double specials[] = {0.0,
                                 -0.0,
                                 std::numeric_limits<double>::quiet_NaN(),
                                 std::numeric_limits<double>::infinity(),
                                 -std::numeric_limits<double>::infinity(),
                                 std::numeric_limits<double>::max(),
                                 std::numeric_limits<double>::denorm_min(),
                                 1e-50,
                                 1e50,
                                 1e20,
                                 1e-20};
      return specials[data.ConsumeIntegralInRange<std::size_t>(0, std::size(specials) - 1)];
    }
    default:
      return data.ConsumeFloatingPointInRange<double>(-1.0, 1.0);
  }
}

void print(const QpProblem& p, const QpSolution& s) {
  std::fprintf(stderr, "status %s, x = [%.17g, %.17g, %.17g], %d iterations\n",
               cbf_teleop::toString(s.status), s.x.x(), s.x.y(), s.x.z(), s.iterations);
  std::fprintf(stderr, "target [%.17g, %.17g, %.17g], weight [%.17g, %.17g, %.17g]\n", p.target.x(),
               p.target.y(), p.target.z(), p.weight.x(), p.weight.y(), p.weight.z());
  for (int i = 0; i < std::min(p.num_rows, kQpMaxRows); ++i) {
    std::fprintf(stderr, "row %d: [%.17g, %.17g, %.17g] x <= %.17g\n", i, p.ax[i], p.ay[i], p.az[i],
                 p.b[i]);
  }
}

void check(const char* call, const QpProblem& problem, const QpSettings& settings,
           const QpSolution& s) {
  g_call = call;
  if (static_cast<int>(s.status) > static_cast<int>(QpStatus::kInvalidInput)) {
    fail("status out of the enum");
  }
  if (!s.x.allFinite()) fail("x is not finite");
  if (!std::isfinite(s.relaxation) || s.relaxation < 0.0) fail("relaxation not finite or < 0");
  if (s.active.size < 0 || s.active.size > 3) fail("active set size out of [0, 3]");
  if (s.status != QpStatus::kOptimal) return;
  if (s.iterations > std::max(settings.max_iterations, 0)) {
    std::fprintf(stderr, "iterations %d, max_iterations %d\n", s.iterations,
                 settings.max_iterations);
    fail("optimal after more than max_iterations");
  }
  // The documented postcondition, for a problem the solver accepted.
  const double eps = std::numeric_limits<double>::epsilon();
  for (int i = 0; i < problem.num_rows; ++i) {
    const double norm = std::sqrt(problem.ax[i] * problem.ax[i] + problem.ay[i] * problem.ay[i] +
                                  problem.az[i] * problem.az[i]);
    const double lhs = problem.ax[i] * s.x.x() + problem.ay[i] * s.x.y() + problem.az[i] * s.x.z();
    const double slack =
        (settings.feasibility_tolerance + 64.0 * eps * s.x.lpNorm<Eigen::Infinity>()) * norm;
    // The row's own rounding (|a|·|x| terms) on top of the documented tolerance.
    const double rounding =
        4.0 * eps *
            (std::abs(problem.ax[i] * s.x.x()) + std::abs(problem.ay[i] * s.x.y()) +
             std::abs(problem.az[i] * s.x.z()) + std::abs(problem.b[i])) +
        // In the subnormal range an operation may be off by the smallest
        // subnormal itself.
        8.0 * std::numeric_limits<double>::denorm_min() +
        // Violations below ~1e-150 |a| are not seen: their squares underflow in the solver's
        // test (documented at QpSettings::feasibility_tolerance).
        1e-150 * norm;
    if (std::isfinite(lhs) && lhs - problem.b[i] > slack + rounding) {
      std::fprintf(stderr, "row %d: a.x - b = %.17g > %.17g\n", i, lhs - problem.b[i],
                   slack + rounding);
      print(problem, s);
      std::fprintf(stderr, "settings: max_iterations %d, feasibility %.17g, relaxation %.17g\n",
                   settings.max_iterations, settings.feasibility_tolerance,
                   settings.relaxation_tolerance);
      fail("kOptimal, but a row is violated");
    }
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* bytes, std::size_t size) {
  FuzzedDataProvider data(bytes, size);
  QpProblem problem;
  // Mostly in range; now and then one outside it (must be kInvalidInput, never a read past the
  // arrays).
  problem.num_rows = data.ConsumeBool() ? data.ConsumeIntegralInRange<int>(0, kQpMaxRows)
                                        : data.ConsumeIntegralInRange<int>(-2, kQpMaxRows + 2);
  const int filled = std::max(0, std::min(problem.num_rows, kQpMaxRows));
  for (int i = 0; i < filled; ++i) {
    if (i > 0 && data.ConsumeIntegralInRange<int>(0, 7) == 0) {
      // A copy of an earlier row, possibly negated or scaled: parallel and duplicated rows.
      const int j = data.ConsumeIntegralInRange<int>(0, i - 1);
      const double k = number(data);
      problem.ax[i] = k * problem.ax[j];
      problem.ay[i] = k * problem.ay[j];
      problem.az[i] = k * problem.az[j];
      problem.b[i] = data.ConsumeBool() ? k * problem.b[j] : number(data);
      continue;
    }
    problem.ax[i] = number(data);
    problem.ay[i] = number(data);
    problem.az[i] = number(data);
    problem.b[i] = number(data);
  }
  for (int j = 0; j < 3; ++j) problem.target[j] = number(data);
  for (int j = 0; j < 3; ++j) problem.weight[j] = data.ConsumeBool() ? 1.0 : number(data);

  QpSettings settings;
  if (data.ConsumeBool()) {
    settings.max_iterations = data.ConsumeIntegralInRange<int>(-1, 200);
    settings.feasibility_tolerance = data.ConsumeBool() ? 0.0 : number(data);
    settings.relaxation_tolerance = data.ConsumeBool() ? 1e-9 : number(data);
  }
  QpActiveSet warm;
  const bool use_warm = data.ConsumeBool();
  if (use_warm) {
    warm.size = data.ConsumeIntegralInRange<int>(-1, 4);
    for (int k = 0; k < 3; ++k) {
      warm.rows[k] = data.ConsumeIntegral<std::int8_t>();
      warm.multipliers[k] = number(data);
    }
  }
  const int num_hard_rows = data.ConsumeIntegralInRange<int>(-1, kQpMaxRows + 1);

  const QpSolution plain = cbf_teleop::solveQp(problem, settings, use_warm ? &warm : nullptr);
  check("solveQp", problem, settings, plain);
  const QpSolution relaxed =
      cbf_teleop::solveQpRelaxed(problem, num_hard_rows, settings, use_warm ? &warm : nullptr);
  check("solveQpRelaxed", problem, settings, relaxed);
  // The solution's own active set is a valid warm start of the same problem.
  const QpSolution again = cbf_teleop::solveQp(problem, settings, &plain.active);
  check("solveQp from its own active set", problem, settings, again);

  // The same problem in units 2^e times larger (b, u and the tolerance scaled, A and W not): an
  // exact change of units that reaches the extremes of the exponent range (tiny violations whose
  // squares underflow, vertices near overflow) which the numbers above rarely combine into. Read
  // after everything else, so the inputs above decode as they always have.
  if (data.remaining_bytes() > 0) {
    const int e = data.ConsumeIntegralInRange<int>(-1074, 1023);
    QpProblem scaled = problem;
    for (int i = 0; i < filled; ++i) scaled.b[i] = std::ldexp(problem.b[i], e);
    for (int j = 0; j < 3; ++j) scaled.target[j] = std::ldexp(problem.target[j], e);
    QpSettings scaled_settings = settings;
    scaled_settings.feasibility_tolerance = std::ldexp(settings.feasibility_tolerance, e);
    check("solveQp, scaled units", scaled, scaled_settings,
          cbf_teleop::solveQp(scaled, scaled_settings, use_warm ? &warm : nullptr));
    check("solveQpRelaxed, scaled units", scaled, scaled_settings,
          cbf_teleop::solveQpRelaxed(scaled, num_hard_rows, scaled_settings,
                                     use_warm ? &warm : nullptr));
  }
  return 0;
}
