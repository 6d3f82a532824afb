// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
// Rectifier step time for the paper's three scenarios and both barrier models (mean, and p50 /
// p99 / max of single steps timed one by one), heap allocations per step, and the lock-step
// closed loop's speed (simulated seconds per wall second).
//   taskset -c 1 bench_rectifier [--benchmark_filter=...]
#include <benchmark/benchmark.h>

#include <atomic>
#include <cstdlib>
#include <new>
#include <random>
#include <string>
#include <vector>

#include "../test/support/flight_day.h"
#include "../test/support/scenarios.h"
#include "cbf_teleop/core/angles.h"
#include "cbf_teleop/core/rectifier.h"
#include "cbf_teleop/sim/closed_loop.h"
#include "latency_timer.h"

namespace {
std::atomic<long> g_allocations{0};
}  // namespace

// Counting replacements of the global allocation functions. GCC 12 warns (-Wmismatched-new-delete)
// at every inlined delete that frees with std::free() what this operator new took from
// std::malloc(): a false positive for replaced operators, silenced for this file only.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
#endif
void* operator new(std::size_t size) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(size)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }

namespace cbf_teleop {
namespace {

/// States and pilot commands a flight visits: inside, near walls, pushing out (seeded).
struct Sample {
  CrazyflieCommand pilot;
  VehicleState state;
};

std::vector<Sample> samples(const std::string& scenario) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  std::vector<Sample> out(4096);
  for (Sample& s : out) {
    const double r = scenario == "tube" ? 0.7 + 0.1 * unit(rng) : 0.0;
    const double a = kPi * unit(rng);
    s.state.position_m =
        scenario == "tube"
            ? Eigen::Vector3d(r * std::cos(a), r * std::sin(a), 0.8 + 0.2 * unit(rng))
            : Eigen::Vector3d(unit(rng), unit(rng), 0.8 + 0.2 * unit(rng));
    if (scenario == "obstacle" && std::abs(s.state.position_m.x()) < 0.4)
      s.state.position_m.x() = 0.6;
    s.state.velocity_mps = Eigen::Vector3d(unit(rng), unit(rng), 0.3 * unit(rng));
    s.state.yaw_rad = 0.1 * unit(rng);
    s.state.tilt_rad = 0.3 * std::abs(unit(rng));
    s.pilot =
        CrazyflieCommand{0.5 * unit(rng), 0.5 * unit(rng), 0.0, 42000.0 + 15000.0 * unit(rng)};
  }
  return out;
}

void rectifierStep(benchmark::State& st, const std::string& scenario, BarrierModelKind model) {
  Rectifier rectifier(test::crazyflieRectifier(AttitudeModel::kExact, true, model),
                      test::scenarioBarriers(scenario, model == BarrierModelKind::kPaperEcbf));
  const std::vector<Sample> input = samples(scenario);
  RectifierResult out;
  std::size_t i = 0;
  double t = 0.0;
  long overridden = 0;
  const long allocations_before = g_allocations.load();
  for (auto _ : st) {
    const Sample& s = input[i++ & 4095];
    rectifier.step(s.pilot, s.state, t += 0.01, &out);
    overridden += out.overridden;
    benchmark::DoNotOptimize(out.command);
  }
  st.counters["allocs/step"] = benchmark::Counter(
      static_cast<double>(g_allocations.load() - allocations_before) / st.iterations());
  st.counters["overridden"] = benchmark::Counter(static_cast<double>(overridden) / st.iterations());
  // Single steps timed one by one.
  static const bench::TimerCalibration calibration = bench::calibrateTimer();
  const long before_timed = g_allocations.load();
  const bench::Latency l = bench::measureLatency(200000, calibration, [&](int k) {
    const Sample& s = input[static_cast<std::size_t>(k) & 4095];
    rectifier.step(s.pilot, s.state, t += 0.01, &out);
    return static_cast<int>(out.overridden);
  });
  // measureLatency() allocates its sample buffer once: anything more came from the steps.
  const long timed_allocs = g_allocations.load() - before_timed - 1;
  st.counters["p50_us"] = benchmark::Counter(1e-3 * l.p50);
  st.counters["p99_us"] = benchmark::Counter(1e-3 * l.p99);
  st.counters["max_us"] = benchmark::Counter(1e-3 * l.max);
  st.counters["timed_allocs"] = benchmark::Counter(static_cast<double>(timed_allocs));
}
BENCHMARK_CAPTURE(rectifierStep, box_braking, std::string("box"), BarrierModelKind::kBraking);
BENCHMARK_CAPTURE(rectifierStep, box_paper_ecbf, std::string("box"), BarrierModelKind::kPaperEcbf);
BENCHMARK_CAPTURE(rectifierStep, tube_braking, std::string("tube"), BarrierModelKind::kBraking);
BENCHMARK_CAPTURE(rectifierStep, tube_paper_ecbf, std::string("tube"),
                  BarrierModelKind::kPaperEcbf);
BENCHMARK_CAPTURE(rectifierStep, obstacle_braking, std::string("obstacle"),
                  BarrierModelKind::kBraking);
BENCHMARK_CAPTURE(rectifierStep, obstacle_paper_ecbf, std::string("obstacle"),
                  BarrierModelKind::kPaperEcbf);
BENCHMARK_CAPTURE(rectifierStep, box_robust_braking, std::string("box"),
                  BarrierModelKind::kRobustBraking);
BENCHMARK_CAPTURE(rectifierStep, tube_robust_braking, std::string("tube"),
                  BarrierModelKind::kRobustBraking);
BENCHMARK_CAPTURE(rectifierStep, obstacle_robust_braking, std::string("obstacle"),
                  BarrierModelKind::kRobustBraking);

/// 20 s of flight-day chain in lock-step; reports simulated seconds per wall second.
void closedLoop(benchmark::State& st, const std::string& scenario) {
  ClosedLoopConfig c = test::flightDayConfig(scenario, PilotProfile::kWallPusher, 1);
  c.duration_s = 20.0;
  for (auto _ : st) benchmark::DoNotOptimize(runClosedLoop(c).steps);
  st.counters["sim_s_per_wall_s"] =
      benchmark::Counter(c.duration_s * st.iterations(), benchmark::Counter::kIsRate);
}
BENCHMARK_CAPTURE(closedLoop, box, std::string("box"))->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(closedLoop, tube, std::string("tube"))->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(closedLoop, obstacle, std::string("obstacle"))->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace cbf_teleop

BENCHMARK_MAIN();
