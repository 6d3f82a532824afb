// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
#include "cbf_teleop/training/training_recorder.h"

#include <utility>

namespace cbf_teleop {
namespace training {

TrainingRecorder::TrainingRecorder(const RoundParams& round, std::vector<NamedBarrier> barriers,
                                   double checkpoint_period_s, TrainingLog* log)
    : tracker_(round, std::move(barriers)), log_(log), period_s_(checkpoint_period_s) {}

void TrainingRecorder::handOver(const RoundStats& stats, double wall_start_s, double wall_now_s) {
  if (log_ == nullptr) return;
  if (log_->post(stats, wall_start_s, wall_now_s) || stats.end == RoundEnd::kInProgress) return;
  // A checkpoint that finds the queue full is superseded by the next one; an end must get in.
  end_pending_ = true;
  pending_ = stats;
  pending_wall_start_s_ = wall_start_s;
  pending_wall_now_s_ = wall_now_s;
}

RoundUpdate TrainingRecorder::add(const SupervisedStep& step, double wall_s) {
  if (end_pending_ && log_ != nullptr &&
      log_->post(pending_, pending_wall_start_s_, pending_wall_now_s_)) {
    end_pending_ = false;
  }
  const double previous_wall_start_s = wall_start_s_;
  const RoundUpdate update = tracker_.add(step);
  const RoundStats& stats = tracker_.stats();
  switch (update) {
    case RoundUpdate::kRestarted:
      handOver(tracker_.previous(), previous_wall_start_s, wall_s);
      [[fallthrough]];
    case RoundUpdate::kStarted:
      wall_start_s_ = wall_s;
      next_checkpoint_s_ = stats.start_s + period_s_;
      handOver(stats, wall_start_s_, wall_s);
      break;
    case RoundUpdate::kEnded:
      handOver(stats, wall_start_s_, wall_s);
      break;
    case RoundUpdate::kNone:
      if (tracker_.running() && step.t_s >= next_checkpoint_s_) {
        next_checkpoint_s_ = step.t_s + period_s_;
        handOver(stats, wall_start_s_, wall_s);
      }
      break;
  }
  return update;
}

bool TrainingRecorder::stop(double wall_s, RoundEnd end) {
  if (!tracker_.finish(end)) return false;
  handOver(tracker_.stats(), wall_start_s_, wall_s);
  return true;
}

}  // namespace training
}  // namespace cbf_teleop
