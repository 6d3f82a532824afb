// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
#pragma once

#include <algorithm>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "cbf_teleop/analysis/flight_analysis.h"
#include "cbf_teleop/core/expertise.h"
#include "cbf_teleop/wrapper/config.h"

// The offline replay of rectifier_node on a bag (rectifier_replay): its options, errors and
// report, and BagReplay, which runs it. The parts, one job each: replay_bag.h reads the bag,
// replay_config.h picks the configuration, replay_engine.h re-runs and compares the steps,
// core/flight_analysis.h sums a flight up, replay_writers.h writes the CSV, the summary and the
// text report.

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
  /// "reproduced bit for bit", "mismatch", "no recorded commands to compare".
  std::string message;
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

/// Re-runs rectifier_node offline on a bag, without a ROS master: the same core calls in the
/// same order with the same times as RectifierNode::step(), so that a bag recorded from the
/// node reproduces its commands bit for bit, and a changed configuration or core shows where it
/// first differs.
///
/// How a recorded tick k (a ~status message) is replayed:
///  * Time: t = header.stamp of the status (the node's `now`).
///  * Poses: the node had fused poses_fused poses so far, the last with header.seq pose_seq;
///    the ones it fused since the previous tick are the last (difference of the counts) bag
///    messages up to that seq. More in the bag than that means the node's subscriber queue
///    dropped the oldest while it was stalled, as roscpp does, and they are skipped too.
///  * Joystick: the joy_received_this_tick messages ending at joy_seq, each decoded with
///    mapJoystick() as the callback does (invalid ones dropped, buttons OR-ed, the latest kept),
///    with the recorded joy_receive_stamp as receive time.
///  * The state: StateSource::kEstimator fuses the poses into a StateEstimator and predicts by
///    latency_compensation_s, as the node does; this needs every pose the node fused, from its
///    start, in the bag. kRecorded takes the estimate the status carries (the same doubles). kAuto
///    picks kEstimator when the bag has that history, else kRecorded (a recorder started after
///    the mocap; the estimator's own parameters are then not checked), and falls back to
///    kRecorded from the tick on which the bag lacks a pose the node fused.
///  * Start: at the node's first tick (tick 0) from fresh objects; or, when the bag starts later,
///    ticks are missing or the recorder lost joystick messages the node got, at the next tick at
///    which the node was DISARMED and its inputs are in the bag: nothing the supervisor or the
///    rectifier remembers then matters except the last joystick reading (the arm button's edge),
///    which is replayed into a fresh supervisor first. Ticks before such a point are skipped
///    (ReplayReport::skipped_ticks, notes). Missing ticks or joystick messages while the node was
///    not disarmed cannot be reconstructed: a mismatch ("ticks", "inputs.joy").
///  * Compared per tick, bit for bit: the mode and the command (roll, pitch, yaw rate, thrust
///    PWM), and with kEstimator the estimate (position, velocity, yaw, tilt); each recorded
///    cmd_vel is checked against the replayed Twists nearby in bag time (by value: −0 = +0).
/// Without ~status the ticks are synthesised at node.rate_hz from the first message, and the
/// inputs are those the recorder had received by each tick (bag time); nothing is compared.
/// Restarts of the node in the bag (the tick counter going back) start a new session.
/// The bag's messages of the topics above are held in memory (~100 bytes each).
class BagReplay {
 public:
  explicit BagReplay(ReplayOptions options);
  ~BagReplay();
  BagReplay(const BagReplay&) = delete;
  BagReplay& operator=(const BagReplay&) = delete;

  /// Reads the bag into memory (only the topics above) and loads the configuration. Returns
  /// kNone, or the error with errorMessage() set.
  ReplayError load();
  const std::string& errorMessage() const;

  /// After load(): the configuration of the (first) session, and its barrier names.
  const NodeConfig& config() const;
  /// The parameter tree (YAML text) config() was loaded from.
  const std::string& configText() const;
  std::vector<std::string> barrierNames() const;
  bool hasStatus() const;
  bool hasTruth() const;

  /// Replays every tick, giving each row to `on_row` (may be null). Precondition: load() was
  /// kNone. Call once.
  ReplayReport run(const std::function<void(const ReplayRow&)>& on_row);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace wrapper
}  // namespace cbf_teleop
