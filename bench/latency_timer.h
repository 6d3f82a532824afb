// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
//
// Per-call latency timer shared by the benchmarks (bench/bench_qp.cpp and the solver comparison
// bench/compare/compare_qp.cpp). Header-only; needs only the standard library.
//
// Every call is timed on its own with the time-stamp counter: lfence; rdtsc; lfence, so that the
// timed code can neither start before the first reading nor overlap the second one in the
// out-of-order core. Ticks are converted to nanoseconds with a period calibrated against
// std::chrono::steady_clock over 100 ms. Where there is no TSC (not x86), steady_clock itself is
// the tick source.
//
//   const TimerCalibration cal = calibrateTimer();        // ~0.1 s
//   const Latency l = measureLatency(200000, cal, [&](int k) { return solve(k); });
//
// measureLatency() runs calls/10 warm-up calls, then `calls` timed ones, subtracts the timer's own
// overhead (median of empty measurements) from every sample and returns p50 / p90 / p99 / max in
// ns, plus the mean of the ints that solve(k) returned (e.g. an iteration count). On virtual
// machines the TSC may advance in coarse steps; TimerCalibration::resolution_ticks is the
// smallest non-zero step seen, which quantises every sample.
#pragma once

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <vector>

#if defined(__x86_64__) || defined(__i386__)
#include <x86intrin.h>
#define CBF_TELEOP_BENCH_TSC 1
#endif

namespace cbf_teleop {
namespace bench {

// Current value of the tick counter (serialised rdtsc, or steady_clock without a TSC).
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
inline double tickPeriodNs() {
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

struct TimerCalibration {
  double ns_per_tick;
  std::uint64_t overhead_ticks;    // median of back-to-back measurements around nothing
  std::uint64_t resolution_ticks;  // smallest non-zero step of the counter
  double overheadNs() const { return ns_per_tick * static_cast<double>(overhead_ticks); }
  double resolutionNs() const { return ns_per_tick * static_cast<double>(resolution_ticks); }
};

inline TimerCalibration calibrateTimer() {
  TimerCalibration cal;
  cal.ns_per_tick = tickPeriodNs();
  std::vector<std::uint64_t> empty(100000);
  for (auto& e : empty) {
    const std::uint64_t t0 = ticks();
    const std::uint64_t t1 = ticks();
    e = t1 - t0;
  }
  std::sort(empty.begin(), empty.end());
  cal.overhead_ticks = empty[empty.size() / 2];
  std::uint64_t step = ~std::uint64_t{0};
  for (int k = 0; k < 10000; ++k) {
    const std::uint64_t t0 = ticks();
    std::uint64_t t1 = ticks();
    while (t1 == t0) t1 = ticks();
    step = std::min(step, t1 - t0);
  }
  cal.resolution_ticks = step;
  return cal;
}

// Single-call latencies in ns, and the mean of the values solve(k) returned over the timed calls.
struct Latency {
  double p50, p90, p99, max, mean_value;
};

// Times `calls` single calls solve(k), k = 0, 1, ... (after calls/10 untimed warm-up calls);
// solve returns an int, which is summed (so that the call cannot be optimised away).
template <typename Solve>
Latency measureLatency(int calls, const TimerCalibration& cal, Solve&& solve) {
  std::vector<std::uint64_t> samples(static_cast<std::size_t>(calls));
  long sum = 0;
  for (int k = 0; k < calls / 10; ++k) sum += solve(k);  // warm-up
  sum = 0;
  for (int k = 0; k < calls; ++k) {
    const std::uint64_t t0 = ticks();
    const int value = solve(k);
    const std::uint64_t t1 = ticks();
    sum += value;
    const std::uint64_t dt = t1 - t0;
    samples[static_cast<std::size_t>(k)] = dt > cal.overhead_ticks ? dt - cal.overhead_ticks : 0;
  }
  std::sort(samples.begin(), samples.end());
  auto at = [&](double q) {
    return cal.ns_per_tick *
           static_cast<double>(samples[static_cast<std::size_t>(q * (calls - 1))]);
  };
  return {at(0.5), at(0.9), at(0.99), at(1.0), static_cast<double>(sum) / calls};
}

}  // namespace bench
}  // namespace cbf_teleop
