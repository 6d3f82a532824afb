// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
// BagReplay: reads the bag (replay_bag.cpp), picks the configuration (replay_config.cpp) and
// runs the replay engine (replay_engine.cpp) on them.
#include "cbf_teleop/wrapper/replay/bag_replay.h"

#include <chrono>
#include <utility>

#include "cbf_teleop/wrapper/replay/replay_bag.h"
#include "cbf_teleop/wrapper/replay/replay_config.h"
#include "cbf_teleop/wrapper/replay/replay_engine.h"

namespace cbf_teleop {
namespace wrapper {
namespace {

using Clock = std::chrono::steady_clock;

double secondsSince(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

}  // namespace

struct BagReplay::Impl {
  ReplayOptions options;
  std::string error;
  RecordedBag bag;
  ReplayConfigs configs;
  std::vector<std::string> notes;  ///< Of load(); run() adds its own.
  double read_s = 0.0;
};

BagReplay::BagReplay(ReplayOptions options) : impl_(std::make_unique<Impl>()) {
  impl_->options = std::move(options);
}

BagReplay::~BagReplay() = default;

const std::string& BagReplay::errorMessage() const { return impl_->error; }
const NodeConfig& BagReplay::config() const { return impl_->configs.first(); }
const std::string& BagReplay::configText() const { return impl_->configs.firstText(); }
bool BagReplay::hasStatus() const { return !impl_->bag.statuses.empty(); }
bool BagReplay::hasTruth() const { return !impl_->bag.truth.empty(); }

std::vector<std::string> BagReplay::barrierNames() const {
  std::vector<std::string> names;
  for (const NamedBarrier& b : config().rectifier.barriers) names.push_back(b.name);
  return names;
}

ReplayError BagReplay::load() {
  Impl& d = *impl_;
  if (!d.options.config_files.empty()) {
    const ReplayError e = d.configs.readFiles(d.options.config_files, &d.error);
    if (e != ReplayError::kNone) return e;
  }
  const Clock::time_point start = Clock::now();
  const ReplayError e = readReplayBag(d.options, &d.bag, &d.error);
  if (e != ReplayError::kNone) return e;
  d.read_s = secondsSince(start);
  d.options.reportProgress(0.5);
  d.notes = d.bag.notes;
  const ReplayError c = d.configs.load(d.options, d.bag.configs, &d.notes, &d.error);
  if (c == ReplayError::kBadConfig && d.options.config_files.empty() &&
      d.bag.status_from_other_version) {
    d.error +=
        "\n(the bag was recorded by another version of cbf_teleop, whose parameters this one "
        "reads differently: replay it with --config and parameter files of this version)";
  }
  return c;
}

ReplayReport BagReplay::run(const std::function<void(const ReplayRow&)>& on_row) {
  Impl& d = *impl_;
  ReplayReport report;
  const Clock::time_point start = Clock::now();
  report.config_source = d.configs.source();
  report.config_differences = d.configs.differences();
  report.scenario = config().rectifier.scenario_name;
  report.messages_read = d.bag.messages_read;
  report.read_s = d.read_s;
  report.notes = d.notes;
  if (d.bag.statuses.empty()) {
    replaySynthesisedTicks(d.options, d.bag, d.configs, on_row, &report);
  } else {
    replayRecordedTicks(d.options, d.bag, d.configs, on_row, &report);
  }
  if (!report.config_differences.empty()) {
    report.notes.push_back("--config differs from the configuration recorded in the bag (" +
                           std::to_string(report.config_differences.size()) + " key(s), see " +
                           "config_differences)");
  }
  report.replay_s = secondsSince(start);
  d.options.reportProgress(1.0);
  return report;
}

}  // namespace wrapper
}  // namespace cbf_teleop
