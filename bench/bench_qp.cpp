// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
//
// Solve time of cbf_teleop::solveQp() (Google Benchmark 1.7) on the instances of qp_instances.h.
//
//   bench_qp                      Google Benchmark runs (mean times), then a per-call latency
//                                 table (p50 / p90 / p99 / max of single solves, see below)
//   bench_qp --percentiles_only   only the latency table
//   bench_qp --no_percentiles     only the Google Benchmark runs (all --benchmark_* flags apply)
//
// Cold: a pool of 4096 independent problems per row count (0–3 active rows, with duplicate and
// weakly active rows), cycled so that every call solves a fresh problem. Warm: a slowly changing
// 4096-step sequence solved in order, each call warm-started from the previous solution's active
// set; "seq_cold" is the same sequence without the warm start.
//
// Latency table: every call is timed on its own with the time-stamp counter (lfence-serialised
// rdtsc, calibrated against std::chrono::steady_clock; steady_clock itself where there is no TSC),
// the timer's own overhead (median of empty measurements) subtracted. 200 000 calls per line after
// a warm-up. Serialising each call also stops consecutive solves from overlapping in the
// out-of-order core, so p50 here is a latency and a little above Google Benchmark's mean.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <vector>

#include "cbf_teleop/core/qp.h"
#include "qp_instances.h"

#if defined(__x86_64__) || defined(__i386__)
#include <x86intrin.h>
#define CBF_TELEOP_BENCH_TSC 1
#endif

namespace cbf_teleop {
namespace {

constexpr int kPoolSize = 4096;
constexpr std::uint64_t kPoolSeed = 20260101;
constexpr std::uint64_t kSequenceSeed = 20260202;
const int kRowCounts[] = {1, 6, 12, 20, 32};

const std::vector<bench::QpInstance>& pool(int rows) {
  static std::vector<bench::QpInstance> pools[kQpMaxRows + 1];
  std::vector<bench::QpInstance>& p = pools[rows];
  if (p.empty()) p = bench::makeQpInstances(rows, kPoolSize, kPoolSeed + rows);
  return p;
}

const std::vector<QpProblem>& sequence(int rows) {
  static std::vector<QpProblem> sequences[kQpMaxRows + 1];
  std::vector<QpProblem>& s = sequences[rows];
  if (s.empty()) s = bench::makeQpSequence(rows, kPoolSize, kSequenceSeed + rows);
  return s;
}

void BM_SolveQpCold(benchmark::State& state) {
  const auto& instances = pool(static_cast<int>(state.range(0)));
  std::size_t i = 0;
  long iterations = 0;
  for (auto _ : state) {
    const QpSolution sol = solveQp(instances[i].problem);
    benchmark::DoNotOptimize(sol);
    iterations += sol.iterations;
    i = (i + 1) & (kPoolSize - 1);
  }
  state.counters["qp_iterations"] =
      benchmark::Counter(static_cast<double>(iterations), benchmark::Counter::kAvgIterations);
}

void BM_SolveQpSequenceCold(benchmark::State& state) {
  const auto& problems = sequence(static_cast<int>(state.range(0)));
  std::size_t i = 0;
  long iterations = 0;
  for (auto _ : state) {
    const QpSolution sol = solveQp(problems[i]);
    benchmark::DoNotOptimize(sol);
    iterations += sol.iterations;
    i = (i + 1) & (kPoolSize - 1);
  }
  state.counters["qp_iterations"] =
      benchmark::Counter(static_cast<double>(iterations), benchmark::Counter::kAvgIterations);
}

void BM_SolveQpSequenceWarm(benchmark::State& state) {
  const auto& problems = sequence(static_cast<int>(state.range(0)));
  std::size_t i = 0;
  long iterations = 0;
  QpActiveSet warm;
  const QpSettings settings;
  for (auto _ : state) {
    const QpSolution sol = solveQp(problems[i], settings, &warm);
    benchmark::DoNotOptimize(sol);
    iterations += sol.iterations;
    warm = sol.active;
    i = (i + 1) & (kPoolSize - 1);
  }
  state.counters["qp_iterations"] =
      benchmark::Counter(static_cast<double>(iterations), benchmark::Counter::kAvgIterations);
}

void rowArgs(benchmark::internal::Benchmark* b) {
  for (const int rows : kRowCounts) b->Arg(rows);
}

BENCHMARK(BM_SolveQpCold)->Apply(rowArgs);
BENCHMARK(BM_SolveQpSequenceCold)->Apply(rowArgs);
BENCHMARK(BM_SolveQpSequenceWarm)->Apply(rowArgs);

// ----- Per-call latency ----------------------------------------------------------------------

inline std::uint64_t ticks() {
#if defined(CBF_TELEOP_BENCH_TSC)
  _mm_lfence();
  const std::uint64_t t = __rdtsc();
  _mm_lfence();
  return t;
#else
  return static_cast<std::uint64_t>(std::chrono::steady_clock::now().time_since_epoch().count());
#endif
}

// Nanoseconds per tick.
double tickPeriodNs() {
#if defined(CBF_TELEOP_BENCH_TSC)
  const auto c0 = std::chrono::steady_clock::now();
  const std::uint64_t t0 = ticks();
  while (std::chrono::steady_clock::now() - c0 < std::chrono::milliseconds(100)) {
  }
  const auto c1 = std::chrono::steady_clock::now();
  const std::uint64_t t1 = ticks();
  return std::chrono::duration<double, std::nano>(c1 - c0).count() / static_cast<double>(t1 - t0);
#else
  return 1e9 * std::chrono::steady_clock::period::num / std::chrono::steady_clock::period::den;
#endif
}

struct Latency {
  double p50, p90, p99, max, mean_iterations;
};

// Times `calls` single solves of solve(k) (k = 0, 1, ...); returns percentiles in ns.
template <typename Solve>
Latency measure(int calls, double ns_per_tick, std::uint64_t overhead, Solve&& solve) {
  std::vector<std::uint64_t> samples(static_cast<std::size_t>(calls));
  long iterations = 0;
  for (int k = 0; k < calls / 10; ++k) iterations += solve(k);  // warm-up
  iterations = 0;
  for (int k = 0; k < calls; ++k) {
    const std::uint64_t t0 = ticks();
    const int it = solve(k);
    const std::uint64_t t1 = ticks();
    iterations += it;
    const std::uint64_t dt = t1 - t0;
    samples[static_cast<std::size_t>(k)] = dt > overhead ? dt - overhead : 0;
  }
  std::sort(samples.begin(), samples.end());
  auto at = [&](double q) {
    return ns_per_tick * static_cast<double>(samples[static_cast<std::size_t>(q * (calls - 1))]);
  };
  return {at(0.5), at(0.9), at(0.99), at(1.0), static_cast<double>(iterations) / calls};
}

void printPercentiles() {
  constexpr int kCalls = 200000;
  const double ns_per_tick = tickPeriodNs();
  // Timer overhead: median of back-to-back measurements around nothing.
  std::vector<std::uint64_t> empty(100000);
  for (auto& e : empty) {
    const std::uint64_t t0 = ticks();
    const std::uint64_t t1 = ticks();
    e = t1 - t0;
  }
  std::sort(empty.begin(), empty.end());
  const std::uint64_t overhead = empty[empty.size() / 2];
  // Resolution: the smallest non-zero step of the counter (virtual machines may advance the TSC
  // in coarse steps, which then quantises every sample).
  std::uint64_t step = ~std::uint64_t{0};
  for (int k = 0; k < 10000; ++k) {
    const std::uint64_t t0 = ticks();
    std::uint64_t t1 = ticks();
    while (t1 == t0) t1 = ticks();
    step = std::min(step, t1 - t0);
  }
  std::printf(
      "\nPer-call latency of solveQp() [ns]: %d calls per line, timer overhead %.1f ns "
      "subtracted, timer resolution %.1f ns\n",
      kCalls, ns_per_tick * static_cast<double>(overhead), ns_per_tick * static_cast<double>(step));
  std::printf("%-10s %5s %8s %8s %8s %9s %11s\n", "mode", "rows", "p50", "p90", "p99", "max",
              "iterations");
  auto line = [](const char* mode, int rows, const Latency& l) {
    std::printf("%-10s %5d %8.1f %8.1f %8.1f %9.1f %11.2f\n", mode, rows, l.p50, l.p90, l.p99,
                l.max, l.mean_iterations);
  };
  for (const int rows : kRowCounts) {
    const auto& instances = pool(rows);
    line("cold", rows, measure(kCalls, ns_per_tick, overhead, [&](int k) {
           const QpSolution sol = solveQp(instances[k & (kPoolSize - 1)].problem);
           benchmark::DoNotOptimize(sol);
           return sol.iterations;
         }));
  }
  // The same pools split by the number of active rows m (instance i has m = i mod 4): the spread
  // of the cold distribution is mostly this mix.
  char mode[16];
  for (const int rows : kRowCounts) {
    const auto& instances = pool(rows);
    for (int m = 0; m <= std::min(3, rows); ++m) {
      std::snprintf(mode, sizeof mode, "cold m=%d", m);
      line(mode, rows, measure(kCalls / 4, ns_per_tick, overhead, [&](int k) {
             const QpSolution sol = solveQp(instances[(4 * k + m) & (kPoolSize - 1)].problem);
             benchmark::DoNotOptimize(sol);
             return sol.iterations;
           }));
    }
  }
  for (const int rows : kRowCounts) {
    const auto& problems = sequence(rows);
    line("seq_cold", rows, measure(kCalls, ns_per_tick, overhead, [&](int k) {
           const QpSolution sol = solveQp(problems[k & (kPoolSize - 1)]);
           benchmark::DoNotOptimize(sol);
           return sol.iterations;
         }));
    QpActiveSet warm;
    const QpSettings settings;
    line("seq_warm", rows, measure(kCalls, ns_per_tick, overhead, [&](int k) {
           const QpSolution sol = solveQp(problems[k & (kPoolSize - 1)], settings, &warm);
           benchmark::DoNotOptimize(sol);
           warm = sol.active;
           return sol.iterations;
         }));
  }
}

}  // namespace
}  // namespace cbf_teleop

int main(int argc, char** argv) {
  bool run_benchmarks = true;
  bool run_percentiles = true;
  int kept = 1;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--percentiles_only") == 0) {
      run_benchmarks = false;
    } else if (std::strcmp(argv[i], "--no_percentiles") == 0) {
      run_percentiles = false;
    } else {
      argv[kept++] = argv[i];
    }
  }
  argc = kept;
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  if (run_benchmarks) benchmark::RunSpecifiedBenchmarks();
  if (run_percentiles) cbf_teleop::printPercentiles();
  benchmark::Shutdown();
  return 0;
}
