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
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <vector>

#include "cbf_teleop/core/qp.h"
#include "latency_timer.h"
#include "qp_instances.h"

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

void printPercentiles() {
  constexpr int kCalls = 200000;
  const bench::TimerCalibration timer = bench::calibrateTimer();
  std::printf(
      "\nPer-call latency of solveQp() [ns]: %d calls per line, timer overhead %.1f ns "
      "subtracted, timer resolution %.1f ns\n",
      kCalls, timer.overheadNs(), timer.resolutionNs());
  std::printf("%-10s %5s %8s %8s %8s %9s %11s\n", "mode", "rows", "p50", "p90", "p99", "max",
              "iterations");
  auto line = [](const char* mode, int rows, const bench::Latency& l) {
    std::printf("%-10s %5d %8.1f %8.1f %8.1f %9.1f %11.2f\n", mode, rows, l.p50, l.p90, l.p99,
                l.max, l.mean_value);
  };
  for (const int rows : kRowCounts) {
    const auto& instances = pool(rows);
    line("cold", rows, bench::measureLatency(kCalls, timer, [&](int k) {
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
      line(mode, rows, bench::measureLatency(kCalls / 4, timer, [&](int k) {
             const QpSolution sol = solveQp(instances[(4 * k + m) & (kPoolSize - 1)].problem);
             benchmark::DoNotOptimize(sol);
             return sol.iterations;
           }));
    }
  }
  for (const int rows : kRowCounts) {
    const auto& problems = sequence(rows);
    line("seq_cold", rows, bench::measureLatency(kCalls, timer, [&](int k) {
           const QpSolution sol = solveQp(problems[k & (kPoolSize - 1)]);
           benchmark::DoNotOptimize(sol);
           return sol.iterations;
         }));
    QpActiveSet warm;
    const QpSettings settings;
    line("seq_warm", rows, bench::measureLatency(kCalls, timer, [&](int k) {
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
