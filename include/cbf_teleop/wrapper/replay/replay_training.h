// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
#pragma once

#include <memory>
#include <string>

#include "cbf_teleop/analysis/flight_analysis.h"
#include "cbf_teleop/training/training_log.h"
#include "cbf_teleop/training/training_recorder.h"
#include "cbf_teleop/wrapper/flight/config/training_config.h"
#include "cbf_teleop/wrapper/replay/bag_replay.h"

namespace cbf_teleop {
namespace wrapper {

/// What rectifier_replay --training-db appends a recorded flight's rounds with.
struct ReplayTrainingOptions {
  std::string bag_path;  ///< For the session's source, "replay <bag>".
  std::string database;
  std::string pilot;            ///< "" = the bag's training.pilot_name ("unknown" without one).
  std::string vehicle;          ///< "" = the bag's training.vehicle_name ("crazyflie").
  std::string training_config;  ///< A file with a `training:` block, for bags without one.
};

/// A recorded flight into the training log: the replayed steps scored as the live node scores
/// them (the same TrainingRecorder on the same SupervisedRectifier steps), as a session whose
/// source is "replay <bag>". Times: the recorded ones when the bag ran on wall-clock time, else
/// (simulated time) the time of the replay.
class ReplayTrainingLog {
 public:
  /// After replay.load(). Null with *error set when the options or the configuration cannot
  /// score rounds (every "key: rule").
  static std::unique_ptr<ReplayTrainingLog> open(const BagReplay& replay,
                                                 const ReplayTrainingOptions& options,
                                                 std::string* error);

  /// Every replayed row, in order (a node restart in the bag interrupts a running round).
  void add(const ReplayRow& row);
  /// Ends a round still running (the recording ended while armed) and waits up to timeout_s
  /// for the file. False, with the log's state in *message, if not everything got in; else
  /// what was written.
  bool finish(double timeout_s, std::string* message);

 private:
  ReplayTrainingLog(const TrainingConfig& config, const training::SessionInfo& info,
                    const std::vector<NamedBarrier>& barriers);
  double wallS(double stamp_s);

  TrainingConfig config_;
  training::TrainingLog log_;
  training::TrainingRecorder recorder_;
  bool has_row_ = false;
  std::uint32_t last_tick_ = 0;
  double last_wall_s_ = 0.0;
  bool offset_known_ = false;
  double wall_offset_s_ = 0.0;
  long rounds_ = 0;
};

}  // namespace wrapper
}  // namespace cbf_teleop
