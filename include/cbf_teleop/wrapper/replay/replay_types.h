// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
#pragma once

#include <algorithm>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "cbf_teleop/analysis/flight_analysis.h"
#include "cbf_teleop/core/expertise.h"

// What the offline replay of rectifier_node on a bag (rectifier_replay) is told and what it
// reports: its options, errors, the comparison with the recording and the report. Shared by the
// façade (bag_replay.h) and its parts: replay_bag.h reads the bag, replay_config.h picks the
// configuration, replay_engine.h re-runs and compares the steps, analysis/flight_analysis.h sums
// a flight up, replay_writers.h writes the CSV, the summary and the text report.

namespace cbf_teleop {
namespace wrapper {

/// What the offline replay reads, and how. Topic names are as recorded (absolute); an empty
/// name for an optional topic ignores it.
struct ReplayOptions {
  std::string bag_path;
  /// YAML files merged in order as rosparam loads them (keys of later files win, mergeYaml) and
  /// loaded with loadNodeConfig(). Empty: the parameter tree the node published on config_topic.
  std::vector<std::string> config_files;
  std::string joy_topic = "/joy";      ///< sensor_msgs/Joy, required.
  std::string pose_topic = "/pose";    ///< geometry_msgs/PoseStamped, required.
  std::string cmd_topic = "/cmd_vel";  ///< geometry_msgs/Twist, optional (cross-check).
  std::string status_topic = "/rectifier_node/status";  ///< RectifierStatus, optional.
  std::string config_topic = "/rectifier_node/config";  ///< std_msgs/String, optional.
  std::string truth_topic = "/ground_truth";  ///< nav_msgs/Odometry (simulator), optional.
  /// Where the state the rectifier sees comes from (see BagReplay): kAuto re-runs the state
  /// estimator when the bag holds every pose the node fused, else takes the recorded estimate.
  enum class StateSource { kAuto, kEstimator, kRecorded };
  StateSource state_source = StateSource::kAuto;
  /// A recorded cmd_vel counts as reproduced when a replayed tick whose status the recorder
  /// received within this many seconds of it commanded an equal Twist (IEEE ==) [s].
  double cmd_match_window_s = 0.5;
  /// Called now and then with the fraction done, in [0, 1] (reading is the first half).
  std::function<void(double fraction)> progress;
  /// Calls `progress` (if set) with the fraction clamped to [0, 1].
  void reportProgress(double fraction) const {
    if (progress) progress(std::clamp(fraction, 0.0, 1.0));
  }
  /// Free text stored in the summary as `label` (e.g. "expert, seed 2"), for the figures.
  std::string label;
};

/// Why a replay could not start. Every error comes with a one-line message naming the file,
/// topic or key (BagReplay::errorMessage()); rectifier_replay prints it and exits with 1.
enum class ReplayError : std::uint8_t {
  kNone = 0,
  kMissingFile,   ///< The bag (or a --config file) does not exist or is not a regular file.
  kCorruptBag,    ///< Not a bag, truncated (unindexed) or unreadable in the middle.
  kMissingTopic,  ///< A required topic (joy, pose) is not in the bag.
  kWrongType,     ///< A topic has another message type, or another RectifierStatus version.
  kBadConfig,     ///< No configuration, or one that loadNodeConfig() rejects.
  kUnsupported,   ///< E.g. pose_source: tf, or restarts with different constraint sets.
};
/// "missing file", "corrupt bag", ...: a static string.
const char* toString(ReplayError error);

/// The first difference between the replay and the recording.
struct ReplayMismatch {
  long index = -1;         ///< Row index.
  std::uint32_t tick = 0;  ///< The node's tick counter.
  double stamp_s = 0.0;
  double t_s = 0.0;
  /// "command.roll_rad", "command.pitch_rad", "command.yaw_rate_radps", "command.thrust_pwm",
  /// "mode", "state.position_m.x", ..., "inputs.pose", "inputs.joy", "ticks", "cmd_vel".
  std::string field;
  std::string recorded;  ///< Values as text, %.17g (round trip).
  std::string replayed;
};

/// The replay against what the node recorded.
struct ReplayComparison {
  bool has_recording = false;  ///< The bag had ~status ticks to compare with.
  long ticks_compared = 0;
  long ticks_mismatched = 0;
  bool has_mismatch = false;
  ReplayMismatch first;
  long cmd_vel_checked = 0;  ///< Recorded cmd_vel messages within the replayed ticks.
  long cmd_vel_matched = 0;
  /// All-zero cmd_vel after a session's last tick (no tick within 2 periods after it): the node's
  /// zero thrust on the way out (RectifierNode::publishZeroOnExit()), not compared.
  long cmd_vel_exit_zeros = 0;
  /// Recorded cmd_vel before the first replayed tick or after the last one that match no
  /// replayed command: commands of ticks whose status is not in the recording (it started or
  /// stopped while the node ran), which cannot be checked. Not a mismatch.
  long cmd_vel_unchecked = 0;
  /// Recorded ticks not replayed because an input they used lies beyond the end of its topic's
  /// recording (rosbag stops its topics at slightly different moments). Not a mismatch.
  long ticks_after_recording_end = 0;
  /// "reproduced bit for bit", "mismatch", "no recorded commands to compare", "no recorded
  /// tick could be replayed".
  std::string message;
  /// Ticks were compared and none differed.
  bool matched() const { return has_recording && !has_mismatch && ticks_compared > 0; }
  /// The expertise the node itself reported last while ARMED (status), for reference.
  bool has_recorded_expertise = false;
  Expertise recorded_expertise;
};

/// Everything a replay produced besides the rows.
struct ReplayReport {
  ReplaySummary summary;
  ReplayComparison comparison;
  std::string scenario;
  std::string config_source;  ///< "bag (<topic>)" or the files.
  /// "estimator" (re-run on the bag's poses), "recorded" (the node's published estimate),
  /// or "estimator, ticks synthesised at rate_hz" (a bag without ~status).
  std::string state_source;
  std::vector<std::string> config_differences;  ///< Keys where --config differs from the bag's.
  std::vector<std::string> notes;               ///< What was skipped or assumed, for people.
  long messages_read = 0;
  long skipped_ticks = 0;  ///< Recorded ticks that could not be replayed (see notes).
  double read_s = 0.0;     ///< Wall time to read the bag [s].
  double replay_s = 0.0;   ///< Wall time of the replay itself [s].
};

}  // namespace wrapper
}  // namespace cbf_teleop
