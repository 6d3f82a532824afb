// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
#include "cbf_teleop/wrapper/replay/replay_training.h"

#include <chrono>
#include <vector>

#include "cbf_teleop/core/rectifier.h"
#include "cbf_teleop/wrapper/flight/config/yaml_files.h"

namespace cbf_teleop {
namespace wrapper {
namespace {

/// Stamps before this [s since 1970] (the year 2000) are simulated time, not the calendar.
constexpr double kCalendarStart_s = 946684800.0;

}  // namespace

std::unique_ptr<ReplayTrainingLog> ReplayTrainingLog::open(const BagReplay& replay,
                                                           const ReplayTrainingOptions& options,
                                                           std::string* error) {
  TrainingConfig training = replay.config().training;
  const bool bag_has_block = training.round.validate().empty();
  if (!options.training_config.empty()) {
    YAML::Node tree;
    if (!loadYamlFile(options.training_config, &tree, error)) return nullptr;
    std::vector<std::string> errors;
    YamlReader top(tree, "", &errors);
    training = readTrainingConfig(top);
    if (!top.has("training")) errors.push_back("training: required");
    if (!errors.empty()) {
      *error = options.training_config + ":";
      for (const std::string& e : errors) *error += "\n  " + e;
      return nullptr;
    }
  } else if (!bag_has_block) {
    *error =
        "the bag's configuration has no training block (recorded before the training log): give "
        "--training-config (e.g. config/training.yaml) to say how its rounds are scored";
    return nullptr;
  }
  if (!options.pilot.empty()) training.pilot_name = options.pilot;
  if (!options.vehicle.empty()) training.vehicle_name = options.vehicle;
  if (training.vehicle_name.empty()) training.vehicle_name = "crazyflie";
  training.log.path = options.database;
  const std::vector<std::string> log_errors = training.log.validate();
  if (!log_errors.empty()) {
    *error = "--training-db: " + log_errors.front();
    return nullptr;
  }
  const NodeConfig& config = replay.config();
  // The rectifier's own list: the speed limits it derives come after the scenario's barriers.
  const Rectifier rectifier(config.rectifier.rectifier, config.rectifier.barriers);
  const training::SessionInfo info =
      trainingSession(training, config.rectifier.scenario_name, rectifier.barriers(),
                      replay.configText(), "replay " + options.bag_path);
  return std::unique_ptr<ReplayTrainingLog>(
      new ReplayTrainingLog(training, info, rectifier.barriers()));
}

ReplayTrainingLog::ReplayTrainingLog(const TrainingConfig& config,
                                     const training::SessionInfo& info,
                                     const std::vector<NamedBarrier>& barriers)
    : config_(config),
      log_(config.log, info),
      recorder_(config.round, barriers, config.checkpoint_period_s, &log_) {
  log_.start();
}

double ReplayTrainingLog::wallS(double stamp_s) {
  if (!offset_known_) {
    offset_known_ = true;
    if (stamp_s < kCalendarStart_s) {
      const double now_s =
          std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch())
              .count();
      wall_offset_s_ = now_s - stamp_s;
    }
  }
  return stamp_s + wall_offset_s_;
}

void ReplayTrainingLog::add(const ReplayRow& row) {
  if (row.step == nullptr) return;
  const double wall_s = wallS(row.stamp_s);
  // The tick counter going back: the node restarted, and a round it was flying was cut off.
  if (has_row_ && row.tick < last_tick_) {
    recorder_.stop(last_wall_s_, RoundEnd::kInterrupted);
  }
  if (recorder_.add(*row.step, wall_s) == RoundUpdate::kStarted) ++rounds_;
  has_row_ = true;
  last_tick_ = row.tick;
  last_wall_s_ = wall_s;
}

bool ReplayTrainingLog::finish(double timeout_s, std::string* message) {
  recorder_.stop(last_wall_s_, RoundEnd::kStopped);
  const bool written = log_.flush(timeout_s) && !recorder_.endPending();
  const training::LogStatus status = log_.status();
  if (!written) {
    *message = std::string("training log ") + config_.log.path + ": " + toString(status.state) +
               (status.message.empty() ? "" : " (" + status.message + ")");
    return false;
  }
  *message = std::to_string(rounds_) + " round(s) of " + config_.pilot_name + " appended to " +
             config_.log.path;
  return true;
}

}  // namespace wrapper
}  // namespace cbf_teleop
