// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
// rectifier_replay: re-runs rectifier_node offline on a bag (no ROS master), writes a CSV and a
// summary, and checks that the recorded commands are reproduced bit for bit. See
// include/cbf_teleop/wrapper/replay/bag_replay.h and doc/replay.md.
//   Exit code 0: replayed, and nothing differs from the recording (what could not be checked,
//   e.g. commands after the last recorded status, is a note), 1: error, 2: replayed, but the
//   replay differs from the recording (the first difference is printed).
#include <ros/time.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstring>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "cbf_teleop/wrapper/flight/atomic_file_writer.h"
#include "cbf_teleop/wrapper/replay/bag_replay.h"
#include "cbf_teleop/wrapper/replay/replay_training.h"
#include "cbf_teleop/wrapper/replay/replay_writers.h"

namespace {

using cbf_teleop::wrapper::ReplayOptions;

constexpr char kUsage[] =
    "usage: rectifier_replay BAG [--config A.yaml [B.yaml ...]] [--csv OUT.csv]\n"
    "                        [--summary OUT.yaml] [--joy-topic T] [--pose-topic T]\n"
    "                        [--status-topic T] [--cmd-topic T] [--config-topic T]\n"
    "                        [--truth-topic T] [--state-source auto|estimator|recorded]\n"
    "                        [--label TEXT] [--no-progress]\n"
    "                        [--training-db LAB.sqlite [--pilot NAME] [--vehicle NAME]\n"
    "                         [--training-config training.yaml]]\n"
    "Replays rectifier_node on BAG and compares with the recorded ~status and cmd_vel.\n"
    "  --config       parameter files merged in order like rosparam (default: the YAML the\n"
    "                 node published on --config-topic); e.g. crazyflie2.yaml rectifier.yaml\n"
    "                 joystick/xbox360.yaml scenarios/box.yaml\n"
    "  --csv          one row per tick; --summary: YAML summary (both written atomically)\n"
    "  topics         defaults /joy /pose /rectifier_node/status /cmd_vel\n"
    "                 /rectifier_node/config /ground_truth; '' ignores an optional one\n"
    "  --training-db  append the flight's rounds (armings) to this training log; pilot and\n"
    "                 vehicle default to the bag's training.pilot_name / vehicle_name, the\n"
    "                 scoring to its training block, or --training-config's "
    "(config/training.yaml)\n"
    "exit code: 0 replayed, nothing differs (what could not be checked is noted), 1 error,\n"
    "           2 replayed, and it differs from the recording\n";

/// A progress bar on stderr, shown only on a terminal and only once a replay takes a while.
class ProgressBar {
 public:
  explicit ProgressBar(bool enabled) : enabled_(enabled && ::isatty(STDERR_FILENO) != 0) {}
  ~ProgressBar() { finish(); }

  void update(double fraction) {
    if (!enabled_) return;
    const auto now = std::chrono::steady_clock::now();
    if (now - start_ < std::chrono::milliseconds(500)) return;
    if (shown_ && now - last_ < std::chrono::milliseconds(100) && fraction < 1.0) return;
    last_ = now;
    shown_ = true;
    const int width = 40;
    const int filled = static_cast<int>(fraction * width + 0.5);
    std::fprintf(stderr, "\r[%.*s%*s] %3.0f %%", filled, "########################################",
                 width - filled, "", 100.0 * fraction);
    std::fflush(stderr);
  }
  void finish() {
    if (shown_) std::fprintf(stderr, "\n");
    shown_ = false;
  }

 private:
  bool enabled_;
  bool shown_ = false;
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
  std::chrono::steady_clock::time_point last_ = start_;
};

struct Arguments {
  ReplayOptions options;
  std::string csv_path;
  std::string summary_path;
  bool progress = true;
  std::string training_db;
  std::string pilot;
  std::string vehicle;
  std::string training_config;
};

/// Parses argv; false (with a message on stderr) on a usage error.
bool parse(int argc, char** argv, Arguments* args) {
  ReplayOptions& o = args->options;
  auto value = [&](int* i, std::string* out) {
    if (*i + 1 >= argc) {
      std::fprintf(stderr, "rectifier_replay: %s needs a value\n%s", argv[*i], kUsage);
      return false;
    }
    *out = argv[++*i];
    return true;
  };
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    bool ok = true;
    if (a == "-h" || a == "--help") {
      std::fputs(kUsage, stdout);
      std::exit(0);
    } else if (a == "--config") {
      while (i + 1 < argc && std::strncmp(argv[i + 1], "--", 2) != 0) {
        o.config_files.emplace_back(argv[++i]);
      }
      if (o.config_files.empty()) {
        std::fprintf(stderr, "rectifier_replay: --config needs at least one file\n%s", kUsage);
        return false;
      }
    } else if (a == "--csv") {
      ok = value(&i, &args->csv_path);
    } else if (a == "--summary") {
      ok = value(&i, &args->summary_path);
    } else if (a == "--joy-topic") {
      ok = value(&i, &o.joy_topic);
    } else if (a == "--pose-topic") {
      ok = value(&i, &o.pose_topic);
    } else if (a == "--status-topic") {
      ok = value(&i, &o.status_topic);
    } else if (a == "--cmd-topic") {
      ok = value(&i, &o.cmd_topic);
    } else if (a == "--config-topic") {
      ok = value(&i, &o.config_topic);
    } else if (a == "--truth-topic") {
      ok = value(&i, &o.truth_topic);
    } else if (a == "--label") {
      ok = value(&i, &o.label);
    } else if (a == "--state-source") {
      std::string s;
      ok = value(&i, &s);
      if (ok && s == "auto") {
        o.state_source = ReplayOptions::StateSource::kAuto;
      } else if (ok && s == "estimator") {
        o.state_source = ReplayOptions::StateSource::kEstimator;
      } else if (ok && s == "recorded") {
        o.state_source = ReplayOptions::StateSource::kRecorded;
      } else if (ok) {
        std::fprintf(stderr,
                     "rectifier_replay: --state-source must be auto, estimator or "
                     "recorded (got '%s')\n",
                     s.c_str());
        return false;
      }
    } else if (a == "--training-db") {
      ok = value(&i, &args->training_db);
    } else if (a == "--pilot") {
      ok = value(&i, &args->pilot);
    } else if (a == "--vehicle") {
      ok = value(&i, &args->vehicle);
    } else if (a == "--training-config") {
      ok = value(&i, &args->training_config);
    } else if (a == "--no-progress") {
      args->progress = false;
    } else if (a.size() > 1 && a[0] == '-') {
      std::fprintf(stderr, "rectifier_replay: unknown option %s\n%s", a.c_str(), kUsage);
      return false;
    } else if (o.bag_path.empty()) {
      o.bag_path = a;
    } else {
      std::fprintf(stderr, "rectifier_replay: one bag at a time (got %s and %s)\n",
                   o.bag_path.c_str(), a.c_str());
      return false;
    }
    if (!ok) return false;
  }
  if (o.bag_path.empty()) {
    std::fprintf(stderr, "rectifier_replay: no bag given\n%s", kUsage);
    return false;
  }
  if (args->training_db.empty() &&
      !(args->pilot.empty() && args->vehicle.empty() && args->training_config.empty())) {
    std::fprintf(stderr,
                 "rectifier_replay: --pilot, --vehicle and --training-config go with "
                 "--training-db\n");
    return false;
  }
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  using cbf_teleop::ReplayRow;
  using cbf_teleop::wrapper::AtomicFileWriter;
  using cbf_teleop::wrapper::BagReplay;
  using cbf_teleop::wrapper::ReplayError;
  using cbf_teleop::wrapper::ReplayReport;

  Arguments args;
  if (!parse(argc, argv, &args)) return 1;
  ros::Time::init();  // no master: rosbag only needs the time type

  // Outputs first, so that an unwritable path fails before a long read.
  std::unique_ptr<AtomicFileWriter> csv, summary;
  if (!args.csv_path.empty()) {
    csv = std::make_unique<AtomicFileWriter>(args.csv_path);
    if (!csv->open()) {
      std::fprintf(stderr, "rectifier_replay: %s\n", csv->error().c_str());
      return 1;
    }
  }
  if (!args.summary_path.empty()) {
    summary = std::make_unique<AtomicFileWriter>(args.summary_path);
    if (!summary->open()) {
      std::fprintf(stderr, "rectifier_replay: %s\n", summary->error().c_str());
      return 1;
    }
  }

  ProgressBar bar(args.progress);
  args.options.progress = [&bar](double f) { bar.update(f); };
  BagReplay replay(args.options);
  const ReplayError error = replay.load();
  if (error != ReplayError::kNone) {
    bar.finish();
    std::fprintf(stderr, "rectifier_replay: error (%s): %s\n", toString(error),
                 replay.errorMessage().c_str());
    return 1;
  }
  std::unique_ptr<cbf_teleop::wrapper::ReplayTrainingLog> training;
  if (!args.training_db.empty()) {
    cbf_teleop::wrapper::ReplayTrainingOptions t;
    t.bag_path = args.options.bag_path;
    t.database = args.training_db;
    t.pilot = args.pilot;
    t.vehicle = args.vehicle;
    t.training_config = args.training_config;
    std::string problem;
    training = cbf_teleop::wrapper::ReplayTrainingLog::open(replay, t, &problem);
    if (!training) {
      bar.finish();
      std::fprintf(stderr, "rectifier_replay: --training-db: %s\n", problem.c_str());
      return 1;
    }
  }
  const std::vector<std::string> names = replay.barrierNames();
  const bool truth = replay.hasTruth();
  if (csv) cbf_teleop::wrapper::writeReplayCsvHeader(csv->stream(), names, truth);
  const ReplayReport report = replay.run([&](const ReplayRow& row) {
    if (csv) cbf_teleop::wrapper::writeReplayCsvRow(csv->stream(), row, names, truth);
    if (training) training->add(row);
  });
  bar.finish();
  if (training) {
    std::string message;
    const bool written = training->finish(30.0, &message);
    std::fprintf(written ? stdout : stderr, "rectifier_replay: %s\n", message.c_str());
    if (!written) return 1;
  }

  if (csv && !csv->commit()) {
    std::fprintf(stderr, "rectifier_replay: %s\n", csv->error().c_str());
    return 1;
  }
  if (summary) {
    summary->stream() << cbf_teleop::wrapper::replayReportYaml(report, args.options);
    if (!summary->commit()) {
      std::fprintf(stderr, "rectifier_replay: %s\n", summary->error().c_str());
      return 1;
    }
  }
  std::cout << cbf_teleop::wrapper::formatReplayReport(report);
  std::printf("replay: %ld messages read in %.3f s, %ld ticks replayed in %.3f s (%.0f ticks/s)\n",
              report.messages_read, report.read_s, report.summary.ticks, report.replay_s,
              report.replay_s > 0.0 ? report.summary.ticks / report.replay_s : 0.0);
  // What cannot be checked (no ~status, ticks before the recording's start or after its end)
  // is in the notes; only a difference is exit 2.
  return report.comparison.has_mismatch ? 2 : 0;
}
