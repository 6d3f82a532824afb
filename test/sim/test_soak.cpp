// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
// GIVEN one node — rectifier_node's StepClock and SupervisedRectifier, constructed once — living
// through hours of simulated flying in lock step: sorties of six pilots in the box, one cut short
// by a mocap outage (pose-lost failsafe), one by a dead gamepad (joystick-lost failsafe), each
// re-armed from the floor after the vehicle was carried back; the node's clock on ROS wall time
// (1.8e9 s, where a double resolves 0.24 µs), jumping back an hour once (a restarted /clock);
// every ring of the flight code wrapping many times per sortie (the command history's 512
// entries, the simulator's mocap queue, the supervisor's relaxed-steps window),
// WHEN a sortie is flown again hours later,
// THEN it gives the same figures as its first flight (the node carries nothing from one flight
// to the next that changes how it flies), every sortie ends DISARMED with the failsafes it was
// given and valid commands, and memory stays flat: no heap allocation after the first cycle, RSS
// sampled every simulated hour.
// CBF_TELEOP_SOAK_HOURS (default 2) sets the simulated time; scripts/test.sh's long mode flies 24.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <new>
#include <string>
#include <vector>

#include "cbf_teleop/core/state_estimator.h"
#include "cbf_teleop/sim/soak.h"
#include "scenarios.h"

// Counting replacements of the global allocation functions: the soak must not allocate once its
// first cycle has flown.
namespace {
std::atomic<long> g_allocations{0};
}  // namespace

#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
void* operator new(std::size_t size) {
  ++g_allocations;
  if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t size) { return operator new(size); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
#pragma GCC diagnostic pop

namespace cbf_teleop {
namespace {

/// Resident set size of this process [bytes], read without allocating; −1 if unknown.
long residentBytes() {
  const int fd = ::open("/proc/self/statm", O_RDONLY);
  if (fd < 0) return -1;
  char text[128] = {0};
  const ssize_t n = ::read(fd, text, sizeof(text) - 1);
  ::close(fd);
  if (n <= 0) return -1;
  long pages_total = 0, pages_resident = 0;
  if (std::sscanf(text, "%ld %ld", &pages_total, &pages_resident) != 2) return -1;
  return pages_resident * ::sysconf(_SC_PAGESIZE);
}

double soakHours() {
  const char* hours = std::getenv("CBF_TELEOP_SOAK_HOURS");
  return hours != nullptr ? std::atof(hours) : 2.0;
}

SoakSortie sortie(PilotProfile profile, std::uint64_t seed, SortieFault fault = SortieFault::kNone,
                  double fault_duration_s = 0.0) {
  SoakSortie s;
  s.pilot = crazyfliePilotParams(profile, paperPilotScene(PilotSceneKind::kBox), seed);
  s.pilot.duration_s = 32.0;  // then it lands and disarms
  s.fault = fault;
  s.fault_start_s = 15.0;
  s.fault_duration_s = fault_duration_s;
  return s;
}

SoakParams boxSoak(double hours) {
  SoakParams p;
  ClosedLoopConfig& c = p.flight;
  c.sim = crazyflie2SimParams();
  c.sim.seed = 7;
  c.rectifier = test::crazyflieRectifier(AttitudeModel::kExact, true, BarrierModelKind::kBraking);
  c.barriers = test::scenarioBarriers("box", false);
  c.estimator = test::estimatorParams();
  c.latency_compensation_s = test::kLatencyCompensation_s;
  c.supervisor = test::supervisorParams();
  c.joystick = xbox360Mapping();
  c.control_rate_hz = 100.0;
  // The first sortie stands 10 cm from the x_max wall and arms with the right stick held
  // forward (a thumb on it through the arm presses): the first commands after arming push at
  // the wall, and what the rectifier predicts from them depends on its command history
  // starting empty at every arming.
  SoakSortie bumped = sortie(PilotProfile::kWallPusher, 1);
  bumped.start_m = Eigen::Vector3d(0.9, 0.0, 0.0);
  bumped.arm_pitch_stick = 0.5;
  bumped.arm_stick_s = 1.3;
  p.cycle = {bumped,
             sortie(PilotProfile::kBangBang, 2),
             sortie(PilotProfile::kNovice, 3, SortieFault::kPoseOutage, 2.0),
             sortie(PilotProfile::kCircler, 4),
             sortie(PilotProfile::kRammer, 5, SortieFault::kJoystickOutage),
             sortie(PilotProfile::kExpert, 6)};
  p.sortie_s = 45.0;
  p.carry_s = 10.0;
  p.duration_s = hours * 3600.0;
  p.clock_start_s = 1.8e9;
  p.clock_jump_back_s = 3600.0;
  return p;
}

/// The same figure, to the bit. On ROS wall time every step time of the soak lies in
/// [2^30, 2^31) s, where a double resolves 2^-22 s: the clock at each sortie's start is on that
/// grid, so the sortie's step times differ from it by the same rounded amounts in every sortie.
/// A later flight can only differ through what the node kept from earlier ones.
bool near(double a, double b) { return a == b || (std::isnan(a) && std::isnan(b)); }

/// The first difference between two flights' figures, or "".
std::string differs(const SortieRecord& a, const SortieRecord& b) {
  const FlightSummary& x = a.summary;
  const FlightSummary& y = b.summary;
  char text[200];
  auto say = [&text](const char* what, double u, double v) {
    std::snprintf(text, sizeof(text), "%s: %.17g then %.17g", what, u, v);
    return std::string(text);
  };
  if (x.steps != y.steps) return say("rectifier steps", x.steps, y.steps);
  if (x.overridden_steps != y.overridden_steps) {
    return say("overridden steps", x.overridden_steps, y.overridden_steps);
  }
  if (x.relaxed_steps != y.relaxed_steps)
    return say("relaxed steps", x.relaxed_steps, y.relaxed_steps);
  if (x.crashed != y.crashed) return "crash: " + x.crash + " then " + y.crash;
  if (!near(x.deepest_violation_m, y.deepest_violation_m)) {
    return say("deepest violation [m]", x.deepest_violation_m, y.deepest_violation_m);
  }
  if (!near(x.airborne_s, y.airborne_s)) return say("airborne [s]", x.airborne_s, y.airborne_s);
  for (std::size_t i = 0; i < x.barriers.size() && i < y.barriers.size(); ++i) {
    if (!near(x.barriers[i].min_h_m, y.barriers[i].min_h_m)) {
      return say(("min h of " + x.barriers[i].name).c_str(), x.barriers[i].min_h_m,
                 y.barriers[i].min_h_m);
    }
  }
  if (!near(x.expertise.acceleration_m2ps4, y.expertise.acceleration_m2ps4)) {
    return say("expertise [(m/s^2)^2]", x.expertise.acceleration_m2ps4,
               y.expertise.acceleration_m2ps4);
  }
  if (a.failsafes != b.failsafes) return "failsafes entered differ";
  if (a.armed != b.armed || a.final_mode != b.final_mode) return "modes differ";
  return "";
}

TEST(Soak, ASortieFlownHoursLaterGivesTheFiguresOfItsFirstFlightAndMemoryStaysFlat) {
  const SoakParams params = boxSoak(soakHours());
  const std::size_t cycle = params.cycle.size();
  long compared = 0, differing = 0;
  std::string first_difference;
  // Allocations by the soak between two of these calls, after its first cycle (this callback's
  // own, a failure message, are not the soak's).
  long allocations_after = 0, at_last_exit = 0;
  std::vector<long> rss;
  rss.reserve(64);
  double next_sample_s = 1e300;
  const SoakReport report = runSoak(params, [&](const SortieRecord& r, const SoakReport& so_far) {
    if (r.index >= static_cast<long>(cycle)) allocations_after += g_allocations - at_last_exit;
    struct AtExit {
      long* at;
      ~AtExit() { *at = g_allocations; }
    } at_exit{&at_last_exit};
    if (r.index >= static_cast<long>(cycle)) {
      const std::string d = differs(so_far.first_of_slot[r.slot], r);
      ++compared;
      if (!d.empty()) {
        if (differing++ == 0) {
          first_difference = "sortie " + std::to_string(r.index) + " (slot " +
                             std::to_string(r.slot) + ", " + std::to_string(r.start_s / 3600.0) +
                             " h): " + d;
        }
      }
    }
    // RSS after the first cycle (start-up done), then each simulated hour.
    if (r.index == static_cast<long>(cycle) - 1) next_sample_s = r.start_s;
    if (r.index >= static_cast<long>(cycle) - 1 && r.start_s >= next_sample_s &&
        rss.size() < rss.capacity()) {
      rss.push_back(residentBytes());
      next_sample_s = 3600.0 * (std::floor(r.start_s / 3600.0) + 1.0);
    }
    EXPECT_EQ(r.final_mode, FlightMode::kDisarmed) << "sortie " << r.index;
    EXPECT_TRUE(r.armed) << "sortie " << r.index;
    EXPECT_TRUE(r.commands_valid) << "sortie " << r.index;
    const SoakSortie& s = params.cycle[r.slot];
    EXPECT_EQ(r.failsafes[static_cast<std::size_t>(FailsafeCause::kPoseLost)],
              s.fault == SortieFault::kPoseOutage ? 1 : 0)
        << "sortie " << r.index;
    EXPECT_EQ(r.failsafes[static_cast<std::size_t>(FailsafeCause::kJoystickLost)],
              s.fault == SortieFault::kJoystickOutage ? 1 : 0)
        << "sortie " << r.index;
  });

  std::printf(
      "soak: %.1f h simulated, %ld sorties, %ld node steps, %.1f h armed, %ld re-arms, "
      "failsafes: pose %ld, joystick %ld; %ld later flights compared with their first\n",
      report.simulated_s / 3600.0, report.sorties, report.steps, report.armed_s / 3600.0,
      report.re_arms, report.failsafes[1], report.failsafes[2], compared);
  rss.push_back(residentBytes());
  std::printf("soak: RSS after the first cycle, each simulated hour and at the end [kB]:");
  for (long b : rss) std::printf(" %ld", b / 1024);
  std::printf("\nsoak: heap allocations after the first cycle: %ld\n", allocations_after);

  EXPECT_GE(report.sorties, static_cast<long>(2 * cycle)) << "a soak flies every sortie twice";
  EXPECT_EQ(differing, 0) << differing << " of " << compared
                          << " sorties flown again differ from their first flight; the first: "
                          << first_difference;
  EXPECT_EQ(report.re_arms, report.sorties - 1);
  EXPECT_EQ(report.clock_backward_jumps, 1);
  EXPECT_TRUE(report.commands_valid);
  EXPECT_EQ(allocations_after, 0) << "the soak allocated after its first cycle";
  ASSERT_GE(rss.size(), 2u);
  for (std::size_t i = 1; i < rss.size(); ++i) {
    EXPECT_LE(rss[i], rss[0] + 1024 * 1024) << "RSS grew by more than 1 MB (sample " << i << ")";
  }
}

TEST(Soak, AnEstimatorFedPastTwoToThe31PosesWithoutAGapStaysInitialised) {
  // A mocap that streams without a gap for 25 days at 1 kHz: the count of poses since the
  // estimator's start passes 2^31 (where a 32-bit int overflowed and the estimator read as not
  // initialised, every arm refused and every flight a pose-lost failsafe). 2^31 poses take
  // minutes: CBF_TELEOP_LONG=1 only (scripts/test.sh's long mode).
  if (std::getenv("CBF_TELEOP_LONG") == nullptr) GTEST_SKIP() << "CBF_TELEOP_LONG=1 runs it";
  StateEstimator estimator(test::estimatorParams());
  const Eigen::Quaterniond level = Eigen::Quaterniond::Identity();
  const long long n = (1LL << 31) + 16;
  bool always = true;
  for (long long k = 0; k < n; ++k) {
    estimator.addPose(static_cast<double>(k) * 1e-3, Eigen::Vector3d(0.0, 0.0, 0.8), level);
    if ((k & 0xfffffff) == 0xfffffff || k >= n - 16) always = always && estimator.initialized();
  }
  EXPECT_TRUE(always);
  EXPECT_TRUE(estimator.initialized());
}

}  // namespace
}  // namespace cbf_teleop
