// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
#pragma once

#include <vector>

#include "cbf_teleop/analysis/training_round.h"
#include "cbf_teleop/training/training_log.h"

namespace cbf_teleop {
namespace training {

/// Rounds from steps into the training log: a RoundTracker, and when to hand its state over —
/// at the arming step, every checkpoint_period_s of the round (so a process killed mid-round
/// leaves at most that much unwritten), and at the end. An end that finds the log's queue full is
/// handed over again at the next steps until it is taken, so a round is never left "in progress"
/// by a busy writer. What rectifier_node, rectifier_replay and the simulated rounds share.
/// No allocation and no waiting in add().
class TrainingRecorder {
 public:
  /// Preconditions: round.validate() is empty, checkpoint_period_s in [0.1, 60]; `log` outlives
  /// this (it may be null: rounds are then only tracked).
  TrainingRecorder(const RoundParams& round, std::vector<NamedBarrier> barriers,
                   double checkpoint_period_s, TrainingLog* log);

  /// The next step, at wall-clock time wall_s [s since 1970, UTC] (the replay: the recorded
  /// time).
  RoundUpdate add(const SupervisedStep& step, double wall_s);
  /// Ends a running round as `end` at wall_s and hands it over: kStopped when the node stops or
  /// a bag or a simulated flight ends, kInterrupted when a replayed node restarted mid-round.
  /// Returns false if none was running.
  bool stop(double wall_s, RoundEnd end = RoundEnd::kStopped);

  const RoundTracker& tracker() const { return tracker_; }
  /// True while an ended round waits to be handed over (the log's queue was full).
  bool endPending() const { return end_pending_; }

 private:
  void handOver(const RoundStats& stats, double wall_start_s, double wall_now_s);

  RoundTracker tracker_;
  TrainingLog* log_;
  double period_s_;
  double next_checkpoint_s_ = 0.0;
  double wall_start_s_ = 0.0;  ///< Of the running round.
  bool end_pending_ = false;
  RoundStats pending_;
  double pending_wall_start_s_ = 0.0;
  double pending_wall_now_s_ = 0.0;
};

/// Bounds of TrainingRecorder's checkpoint period [s].
constexpr double kMinCheckpointPeriod_s = 0.1;
constexpr double kMaxCheckpointPeriod_s = 60.0;

}  // namespace training
}  // namespace cbf_teleop
