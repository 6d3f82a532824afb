// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
// Rectifier step time for the paper's three scenarios, heap allocations per step, and the
// lock-step closed loop's speed (simulated seconds per wall second).
//   bench_rectifier [--benchmark_filter=...]
#include <benchmark/benchmark.h>

#include <atomic>
#include <cstdlib>
#include <new>
#include <random>
#include <string>
#include <vector>

#include "../test/core/scenarios.h"
#include "cbf_teleop/core/closed_loop.h"
#include "cbf_teleop/core/rectifier.h"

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
    const double a = M_PI * unit(rng);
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

void rectifierStep(benchmark::State& st, const std::string& scenario) {
  Rectifier rectifier(test::crazyflieRectifier(AttitudeModel::kExact, true),
                      test::scenarioBarriers(scenario));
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
}
BENCHMARK_CAPTURE(rectifierStep, box, std::string("box"));
BENCHMARK_CAPTURE(rectifierStep, tube, std::string("tube"));
BENCHMARK_CAPTURE(rectifierStep, obstacle, std::string("obstacle"));

/// 20 s of flight-day chain in lock-step; reports simulated seconds per wall second.
void closedLoop(benchmark::State& st, const std::string& scenario) {
  ClosedLoopConfig c;
  c.sim = crazyflie2SimParams();
  c.rectifier = test::crazyflieRectifier(AttitudeModel::kExact, true);
  c.barriers = test::scenarioBarriers(scenario);
  c.estimator = test::estimatorParams();
  c.latency_compensation_s = test::kLatencyCompensation_s;
  c.supervisor = test::supervisorParams();
  c.joystick = xbox360Mapping();
  const PilotSceneKind kind = scenario == "box"    ? PilotSceneKind::kBox
                              : scenario == "tube" ? PilotSceneKind::kTube
                                                   : PilotSceneKind::kObstacle;
  c.pilot = crazyfliePilotParams(PilotProfile::kWallPusher, paperPilotScene(kind), 1);
  c.duration_s = 20.0;
  c.start_m = scenario == "tube" ? Eigen::Vector3d(0.7, 0.0, 0.0) : Eigen::Vector3d(0.73, 0.0, 0.0);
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
