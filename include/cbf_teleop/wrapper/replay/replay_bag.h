// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
#pragma once

#include <geometry_msgs/Twist.h>
#include <ros/time.h>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <algorithm>
#include <cstdint>
#include <string>
#include <vector>

#include "cbf_teleop/core/command.h"
#include "cbf_teleop/core/expertise.h"
#include "cbf_teleop/core/flight_supervisor.h"
#include "cbf_teleop/core/rectifier.h"
#include "cbf_teleop/wrapper/replay/replay_types.h"

// Reading a bag for the replay (BagReplay): the recorded messages of the replayed topics as
// compact samples, checked for topic and type, and the sequence-number lookups that tie a
// status to the inputs it names. The only part of the replay that needs rosbag.

namespace cbf_teleop {
namespace wrapper {

/// A geometry_msgs/PoseStamped as recorded: bag (receive) time, header and pose.
struct PoseSample {
  ros::Time bag_time;
  ros::Time stamp;
  std::uint32_t seq = 0;
  Eigen::Vector3d position_m;  ///< World ENU [m].
  Eigen::Quaterniond orientation;
};

/// A sensor_msgs/Joy as recorded.
struct JoySample {
  ros::Time bag_time;
  ros::Time stamp;
  std::uint32_t seq = 0;
  std::vector<float> axes;
  std::vector<std::int32_t> buttons;
};

/// The fields of a cbf_teleop/RectifierStatus that the replay uses (see RectifierStatus.msg).
struct StatusSample {
  ros::Time bag_time;
  ros::Time stamp;  ///< The step's time (the node's `now`).
  std::uint32_t tick = 0;
  std::uint32_t poses_fused = 0;
  std::uint32_t pose_seq = 0;
  std::uint32_t joy_received = 0;
  std::uint32_t joy_received_this_tick = 0;
  std::uint32_t joy_seq = 0;
  ros::Time joy_receive_stamp;
  std::uint8_t mode = 0;  ///< FlightMode as recorded.
  bool estimator_initialized = false;
  VehicleState state;
  /// state's measured attitude (roll, pitch, its age) was recorded: a status from before it
  /// leaves them level and fresh, and they are not compared.
  bool attitude_recorded = false;
  /// state's coasting flag and barrier margin were recorded (a status from before them leaves
  /// them to be worked out from the pose age, as the estimator would).
  bool coast_recorded = false;
  double pose_age_s = 0.0;
  CrazyflieCommand command;
  Expertise expertise;
  LinkObservation link;
  InputSources sources;  ///< Publishers, clock and parameters as the node saw them.
};

/// A geometry_msgs/Twist (cmd_vel) as recorded.
struct CmdSample {
  ros::Time bag_time;
  geometry_msgs::Twist twist;
};

/// The position of a nav_msgs/Odometry (the simulator's ground truth).
struct TruthSample {
  double stamp_s = 0.0;  ///< header.stamp [s].
  Eigen::Vector3d position_m;
};

/// A std_msgs/String of the node's ~config (the parameter tree as YAML).
struct RecordedConfig {
  ros::Time bag_time;
  std::string yaml;
};

/// What a replay reads from a bag: compact copies of the messages (~100 bytes each), in bag
/// order; truth sorted by stamp. Consecutive equal configurations are kept once.
struct RecordedBag {
  std::vector<PoseSample> poses;
  std::vector<JoySample> joys;
  std::vector<StatusSample> statuses;
  std::vector<CmdSample> cmds;
  std::vector<TruthSample> truth;
  std::vector<RecordedConfig> configs;
  long messages_read = 0;
  /// ~status was recorded with another definition of RectifierStatus than this build's.
  bool status_from_other_version = false;
  std::vector<std::string> notes;  ///< What reading skipped or assumed, for people.
};

/// Reads the topics of `options` from options.bag_path into `bag` (progress up to 0.5). Checks
/// that the file is a readable, indexed bag, that the required topics (joy, pose) are in it and
/// that every topic has the expected type and, but for ~status, definition (md5). ~status is
/// read by field name with the definition each connection carries (RecordedStatusReader), so
/// that a bag of another version of this package replays too; a status whose definition lacks
/// what the replay needs is skipped, with a note. Returns kNone, or the error with a one-line
/// message in `error` naming the file, topic or option (kMissingFile, kCorruptBag,
/// kMissingTopic, kWrongType).
ReplayError readReplayBag(const ReplayOptions& options, RecordedBag* bag, std::string* error);

/// False, with "no such file" or "not a regular file" in `why`, unless `path` is a regular file.
bool isRegularFile(const std::string& path, std::string* why);

/// Bag time differences larger than this between a status and the input it names are not the
/// same message (a publisher that restarted and reused the seq) [s].
constexpr double kSeqSearchWindow_s = 5.0;

/// Index of the first sample at or after `from` with header.seq `seq` whose bag time is within
/// kSeqSearchWindow_s of `near`, or −1. Samples are in bag order.
template <typename Sample>
long locateSeq(const std::vector<Sample>& v, std::uint32_t seq, long from, const ros::Time& near) {
  const double t = near.toSec();
  for (long j = std::max(0L, from); j < static_cast<long>(v.size()); ++j) {
    const double bt = v[j].bag_time.toSec();
    if (bt > t + kSeqSearchWindow_s) break;
    if (v[j].seq == seq && bt >= t - kSeqSearchWindow_s) return j;
  }
  return -1;
}

/// Whether `b` comes after `a` in a uint32 sequence that wraps at 2^32 (a header.seq, the node's
/// counters): b − a (mod 2^32) in [1, 2^31).
inline bool seqAfter(std::uint32_t a, std::uint32_t b) {
  const std::uint32_t d = b - a;
  return d != 0 && d < 0x80000000u;
}

/// Statuses this close to the tick counter's wrap at 2^32 on either side count as one session.
constexpr std::uint32_t kTickWrapWindow = 1u << 16;

/// Whether the node's tick counter going from `previous` to `next` (statuses may be missing in
/// between) is the same run of the node: it went up, or it wrapped at 2^32. Anything else is a
/// restart (the counter starts at 0 again).
inline bool tickContinues(std::uint32_t previous, std::uint32_t next) {
  return next > previous || (previous >= 0u - kTickWrapWindow && next < kTickWrapWindow);
}

/// Whether samples first..last have consecutive header.seq (none of them lost).
template <typename Sample>
bool seqContiguous(const std::vector<Sample>& v, long first, long last) {
  for (long j = first + 1; j <= last; ++j) {
    if (v[j].seq != v[j - 1].seq + 1) return false;
  }
  return true;
}

}  // namespace wrapper
}  // namespace cbf_teleop
