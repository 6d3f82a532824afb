// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
// The control loop's side of the training log allocates nothing: GIVEN a recorder feeding a
// running log (its writer thread busy with the file), WHEN 2,000 steps go through
// TrainingRecorder::add() at about 1 kHz (rounds starting, checkpoints, ends) THEN the calling
// thread made no heap allocation in them, and every round is in the file. The global allocation
// functions are replaced here to count, per thread, so the writer's own allocations do not count.
#include <gtest/gtest.h>

#include <chrono>
#include <cstdlib>
#include <new>
#include <string>
#include <thread>

#include "cbf_teleop/training/training_recorder.h"

namespace {
thread_local long t_allocations = 0;
}  // namespace

#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
#endif
void* operator new(std::size_t size) {
  ++t_allocations;
  if (void* p = std::malloc(size)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }

namespace cbf_teleop {
namespace training {
namespace {

TEST(TrainingRecorder, TheControlLoopsSideDoesNotAllocate) {
  std::string dir = "/tmp/cbf_recorder_allocations_XXXXXX";
  ASSERT_NE(mkdtemp(&dir[0]), nullptr);
  SessionInfo info;
  info.pilot = "ada";
  info.vehicle = "cf1";
  info.scenario = "box";
  info.config_digest = "d";
  info.source = "test";
  info.round.override_threshold_mps2 = 0.2;
  info.round.airborne_above_arming_m = 0.05;
  info.round.entry_margin_m = 0.05;
  std::vector<NamedBarrier> barriers(1);
  barriers[0].name = "floor";
  barriers[0].barrier = Barrier::halfSpace(Eigen::Vector3d::UnitZ(), 0.6);
  describeConstraints(barriers, &info);
  LogOptions options;
  options.path = dir + "/lab.sqlite";
  TrainingLog log(options, info);
  log.start();
  TrainingRecorder recorder(info.round, barriers, 0.1, &log);

  SupervisorDecision armed, disarmed;
  armed.mode = FlightMode::kArmed;
  armed.pose_fresh = true;
  disarmed.mode = FlightMode::kDisarmed;
  disarmed.pose_fresh = true;
  disarmed.events[0].event = SupervisorEvent::kDisarmedByButton;
  disarmed.num_events = 1;
  RectifierResult result;
  result.u_hat_mps2 = Eigen::Vector3d(0.5, 0.0, 0.0);
  SupervisedStep step;
  step.estimator_initialized = true;
  step.result = &result;

  long allocations = 0;
  long rounds = 0;
  for (int k = 0; k < 2000; ++k) {
    const int phase = k % 100;  // a 1 s round every 100 steps, checkpoints every 0.1 s
    step.t_s = 0.01 * k;
    step.just_armed = phase == 0;
    step.rectified = phase != 99;
    step.decision = phase == 99 ? &disarmed : &armed;
    step.state.position_m = Eigen::Vector3d(0.0, 0.0, 0.5 + 0.005 * phase);
    const long before = t_allocations;
    rounds += recorder.add(step, 1.7e9 + step.t_s) == RoundUpdate::kStarted ? 1 : 0;
    allocations += t_allocations - before;
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  EXPECT_EQ(allocations, 0);
  EXPECT_EQ(rounds, 20);
  ASSERT_TRUE(log.flush(30.0)) << log.status().message;
  EXPECT_EQ(log.status().rounds_written, 20);
}

}  // namespace
}  // namespace training
}  // namespace cbf_teleop
