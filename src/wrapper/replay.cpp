// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
#include "cbf_teleop/wrapper/replay.h"

#include <cbf_teleop/RectifierStatus.h>
#include <geometry_msgs/PoseStamped.h>
#include <geometry_msgs/Twist.h>
#include <nav_msgs/Odometry.h>
#include <ros/message_traits.h>
#include <rosbag/bag.h>
#include <rosbag/exceptions.h>
#include <rosbag/view.h>
#include <sensor_msgs/Joy.h>
#include <std_msgs/String.h>
#include <sys/stat.h>
#include <unistd.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <map>
#include <sstream>

#include "cbf_teleop/core/barrier.h"
#include "cbf_teleop/core/flight_monitor.h"
#include "cbf_teleop/core/state_estimator.h"
#include "cbf_teleop/core/supervised_rectifier.h"
#include "cbf_teleop/core/thrust_map.h"
#include "cbf_teleop/wrapper/conversions.h"

namespace cbf_teleop {
namespace wrapper {
namespace {

using Clock = std::chrono::steady_clock;

double secondsSince(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

/// Bag time differences larger than this between a status and the input it names are not the
/// same message (a publisher that restarted and reused the seq) [s].
constexpr double kSeqSearchWindow_s = 5.0;

// Compact copies of the recorded messages: a long bag stays in memory at ~100 bytes a message.
struct PoseSample {
  ros::Time bag_time;
  ros::Time stamp;
  std::uint32_t seq = 0;
  Eigen::Vector3d position_m;
  Eigen::Quaterniond orientation;
};

struct JoySample {
  ros::Time bag_time;
  ros::Time stamp;
  std::uint32_t seq = 0;
  std::vector<float> axes;
  std::vector<std::int32_t> buttons;
};

struct StatusSample {
  ros::Time bag_time;
  ros::Time stamp;
  std::uint32_t tick = 0;
  std::uint32_t poses_fused = 0;
  std::uint32_t pose_seq = 0;
  std::uint32_t joy_received = 0;
  std::uint32_t joy_received_this_tick = 0;
  std::uint32_t joy_seq = 0;
  ros::Time joy_receive_stamp;
  std::uint8_t mode = 0;
  bool estimator_initialized = false;
  VehicleState state;
  double pose_age_s = 0.0;
  CrazyflieCommand command;
  Expertise expertise;
};

struct CmdSample {
  ros::Time bag_time;
  geometry_msgs::Twist twist;
};

struct TruthSample {
  double stamp_s = 0.0;
  Eigen::Vector3d position_m;
};

struct ConfigSample {
  ros::Time bag_time;
  int index = 0;  ///< Into Impl::configs.
};

bool sameBits(double a, double b) {
  std::uint64_t x = 0, y = 0;
  std::memcpy(&x, &a, sizeof(x));
  std::memcpy(&y, &b, sizeof(y));
  return x == y;
}

/// cmd_vel is compared by value (IEEE ==): −0 and +0 are the same command for crazyflie_server,
/// and versions of toTwist() differ in it. The status' command is compared bit for bit.
bool sameTwist(const geometry_msgs::Twist& a, const geometry_msgs::Twist& b) {
  return a.linear.x == b.linear.x && a.linear.y == b.linear.y && a.linear.z == b.linear.z &&
         a.angular.x == b.angular.x && a.angular.y == b.angular.y && a.angular.z == b.angular.z;
}

std::string num(double v) {
  char text[40];
  std::snprintf(text, sizeof(text), "%.17g", v);
  return text;
}

std::string twistText(const geometry_msgs::Twist& t) {
  return "linear (" + num(t.linear.x) + ", " + num(t.linear.y) + ", " + num(t.linear.z) +
         "), angular.z " + num(t.angular.z);
}

const char* modeName(std::uint8_t mode) {
  return mode <= static_cast<std::uint8_t>(FlightMode::kEmergency)
             ? toString(static_cast<FlightMode>(mode))
             : "unknown";
}

/// Topic name → (datatype, md5sum) of the bag's connections.
struct TopicInfo {
  std::string datatype;
  std::string md5sum;
};

template <typename M>
TopicInfo typeOf() {
  return TopicInfo{ros::message_traits::DataType<M>::value(),
                   ros::message_traits::MD5Sum<M>::value()};
}

/// Dotted keys where two YAML trees differ (scalars equal as numbers count as equal).
void yamlDifferences(const YAML::Node& a, const YAML::Node& b, const std::string& path,
                     std::vector<std::string>* out) {
  const std::string where = path.empty() ? "(root)" : path;
  if (out->size() >= 20) return;
  if (!a.IsDefined() || a.IsNull()) {
    if (b.IsDefined() && !b.IsNull()) out->push_back(where + ": only in --config");
    return;
  }
  if (!b.IsDefined() || b.IsNull()) {
    out->push_back(where + ": only in the bag's configuration");
    return;
  }
  if (a.IsMap() && b.IsMap()) {
    std::map<std::string, bool> keys;
    // A map or list as a key (as<std::string>() would throw) compares as one placeholder.
    for (const auto& e : a) keys[e.first.IsScalar() ? e.first.Scalar() : "(non-scalar key)"] = true;
    for (const auto& e : b) keys[e.first.IsScalar() ? e.first.Scalar() : "(non-scalar key)"] = true;
    for (const auto& k : keys) {
      yamlDifferences(a[k.first], b[k.first], path.empty() ? k.first : path + "." + k.first, out);
    }
    return;
  }
  if (a.IsSequence() && b.IsSequence()) {
    if (a.size() != b.size()) {
      out->push_back(where + ": " + std::to_string(a.size()) + " entries in the bag, " +
                     std::to_string(b.size()) + " in --config");
      return;
    }
    for (std::size_t i = 0; i < a.size(); ++i) {
      yamlDifferences(a[i], b[i], path + "[" + std::to_string(i) + "]", out);
    }
    return;
  }
  if (a.IsScalar() && b.IsScalar()) {
    const std::string sa = a.Scalar(), sb = b.Scalar();
    if (sa == sb) return;
    double da = 0.0, db = 0.0;
    if (YAML::convert<double>::decode(a, da) && YAML::convert<double>::decode(b, db) && da == db) {
      return;
    }
    out->push_back(where + ": " + sa + " in the bag, " + sb + " in --config");
    return;
  }
  out->push_back(where + ": different kinds of value");
}

/// h of every barrier at a state (NaN without one), see ReplayRow::h.
void barrierValues(const std::vector<NamedBarrier>& barriers, bool have_state,
                   const VehicleState& state, std::vector<double>* h) {
  h->resize(barriers.size());
  for (std::size_t i = 0; i < barriers.size(); ++i) {
    const Barrier& b = barriers[i].barrier;
    if (!have_state) {
      (*h)[i] = std::numeric_limits<double>::quiet_NaN();
    } else if (b.shape == BarrierShape::kHorizontalSpeed) {
      (*h)[i] = speedLimitRow(b, state.velocity_mps).h;
    } else {
      (*h)[i] = evaluateBarrier(b, state.position_m).h;
    }
  }
}

/// RectifierNode's step (the same SupervisedRectifier) with the node's bookkeeping that a replay
/// needs: bag samples in, a ReplayRow out.
class NodeMirror {
 public:
  explicit NodeMirror(const NodeConfig& config)
      : config_(config),
        core_(config.rectifier.rectifier, config.rectifier.barriers, config.rectifier.estimator,
              config.supervisor, config.rectifier.latency_compensation_s) {}

  /// A fresh supervisor and rectifier, no pending joystick message (see
  /// SupervisedRectifier::resetSupervision()).
  void resetSupervisor() { core_.resetSupervision(); }

  /// Gives a fresh supervisor the joystick reading the node had before a sync tick, so that the
  /// arm button's edge is judged as the node judged it.
  void preRoll(const ros::Time& now, const JoystickReading& reading, const ros::Time& received) {
    core_.preRoll(now.toSec(), reading, received.toSec());
  }

  /// RectifierNode::fusePendingPoses() for one pose.
  void fusePose(const PoseSample& p) {
    core_.addPose(p.stamp.toSec(), p.position_m, p.orientation);
  }

  /// RectifierNode::joyCallback() with the receive time the node recorded.
  void receiveJoy(const JoySample& j, const ros::Time& received) {
    core_.receiveJoystick(
        mapJoystick(config_.joystick, j.axes.data(), static_cast<int>(j.axes.size()),
                    j.buttons.data(), static_cast<int>(j.buttons.size())),
        received.toSec());
  }

  /// For a sync tick: the receive time the node had for its last valid message.
  void setJoyReceiveTime(const ros::Time& received) {
    core_.setJoystickReceiveTime(received.toSec());
  }

  /// RectifierNode::step() at `now`; with `recorded`, the estimate is the recorded one (the node
  /// computed it with the same predict() call it fed the rectifier, so the doubles are the
  /// rectifier's input).
  void step(const ros::Time& now, const GivenEstimate* recorded, ReplayRow* row) {
    const SupervisedStep& step = core_.step(now.toSec(), recorded);
    const SupervisorDecision& out = *step.decision;
    const ThrustMapParams& tm = config_.rectifier.rectifier.thrust_map;
    row->stamp_s = step.t_s;
    row->mode = out.mode;
    row->reason = out.reason;
    row->just_armed = step.just_armed;
    row->qp_relaxed = out.qp_relaxed;
    row->rectifier_failed = out.rectifier_failed;
    row->estimator_initialized = step.estimator_initialized;
    row->state = step.state;
    row->pose_age_s = step.pose_age_s;
    row->pilot = step.rectifier_input;
    row->command = out.command;
    row->pilot_thrust_n = pwmToThrust(tm, step.rectifier_input.thrust_pwm);
    row->command_thrust_n = pwmToThrust(tm, out.command.thrust_pwm);
    row->rectified = step.rectified;
    if (step.rectified) row->result = *step.result;
    barrierValues(config_.rectifier.barriers, step.estimator_initialized, step.state, &row->h);
  }

 private:
  const NodeConfig& config_;
  SupervisedRectifier core_;
};

}  // namespace

const char* toString(ReplayError error) {
  switch (error) {
    case ReplayError::kNone:
      return "none";
    case ReplayError::kMissingFile:
      return "missing file";
    case ReplayError::kCorruptBag:
      return "corrupt bag";
    case ReplayError::kMissingTopic:
      return "missing topic";
    case ReplayError::kWrongType:
      return "wrong message type";
    case ReplayError::kBadConfig:
      return "bad configuration";
    case ReplayError::kUnsupported:
      return "unsupported";
  }
  return "unknown";
}

// ---------------------------------------------------------------------------------------------
// FlightAnalyzer
// ---------------------------------------------------------------------------------------------

FlightAnalyzer::FlightAnalyzer(std::vector<std::string> names,
                               std::vector<NamedBarrier> truth_barriers)
    : truth_barriers_(std::move(truth_barriers)) {
  for (std::string& n : names) {
    ConstraintReport r;
    r.name = std::move(n);
    summary_.constraints.push_back(r);
  }
  if (!truth_barriers_.empty()) {
    truth_monitor_ = std::make_unique<FlightMonitor>(truth_barriers_);
    truth_violation_s_.assign(truth_barriers_.size(), 0.0);
  }
}

void FlightAnalyzer::tally(std::vector<ConstraintReport>* reports, std::size_t i, double h,
                           double t_s) {
  ConstraintReport& r = (*reports)[i];
  if (!std::isfinite(h)) return;
  if (!r.engaged && h >= 0.0) r.engaged = true;
  if (r.engaged && h < r.min_h) {
    r.min_h = h;
    r.min_h_t_s = t_s;
  }
}

void FlightAnalyzer::add(const ReplayRow& row) {
  if (!has_previous_) {
    first_stamp_s_ = row.stamp_s;
  } else {
    // The previous tick's decision holds until this one (zero-order hold).
    const double dt = row.stamp_s - previous_.stamp_s;
    if (dt > 0.0 && previous_.mode == FlightMode::kArmed) {
      summary_.armed_s += dt;
      for (std::size_t i = 0; i < summary_.constraints.size() && i < previous_.h.size(); ++i) {
        const ConstraintReport& r = summary_.constraints[i];
        if (r.engaged && previous_.h[i] < 0.0) summary_.constraints[i].time_in_violation_s += dt;
      }
      if (previous_.has_truth && truth_monitor_) {
        const std::vector<BarrierRecord>& records = truth_monitor_->summary().barriers;
        for (std::size_t i = 0; i < truth_barriers_.size(); ++i) {
          if (truth_barriers_[i].barrier.shape == BarrierShape::kHorizontalSpeed) continue;
          const double h =
              evaluateBarrier(truth_barriers_[i].barrier, previous_.truth_position_m).h;
          if (records[i].engaged && h < 0.0) truth_violation_s_[i] += dt;
        }
      }
    }
  }
  const double t = row.stamp_s - first_stamp_s_;
  ++summary_.ticks;
  summary_.duration_s = t;
  if (row.just_armed) {
    ++summary_.flights;
    const Expertise e = expertise_.value();
    if (e.duration_s > 0.0) {
      past_integral_[0] += e.roll_rad2 * e.duration_s;
      past_integral_[1] += e.pitch_rad2 * e.duration_s;
      past_integral_[2] += e.thrust_n2 * e.duration_s;
      past_integral_[3] += e.acceleration_m2ps4 * e.duration_s;
      past_duration_s_ += e.duration_s;
      ++past_flights_with_time_;
    }
    expertise_.reset();
  }
  if (row.mode == FlightMode::kArmed) {
    ++summary_.armed_ticks;
    // As RectifierNode::step(): every ARMED tick with a rectifier result.
    if (row.rectified) {
      const RectifierResult& r = row.result;
      expertise_.add(row.stamp_s, r.pilot, r.rectified, r.u_mps2, r.u_hat_mps2);
      ++summary_.rectified_ticks;
      summary_.overridden_ticks += r.overridden ? 1 : 0;
    }
    summary_.relaxed_ticks += row.qp_relaxed ? 1 : 0;
    summary_.failed_ticks += row.rectifier_failed ? 1 : 0;
    for (std::size_t i = 0; i < summary_.constraints.size() && i < row.h.size(); ++i) {
      tally(&summary_.constraints, i, row.h[i], t);
    }
    if (row.has_truth && truth_monitor_) {
      summary_.has_truth = true;
      truth_monitor_->addTruth(t, row.truth_position_m);
    }
  }
  previous_ = row;
  has_previous_ = true;
}

ReplaySummary FlightAnalyzer::summary() const {
  ReplaySummary s = summary_;
  const Expertise e = expertise_.value();
  if (past_duration_s_ <= 0.0) {
    s.expertise = e;
  } else {
    const double d = past_duration_s_ + e.duration_s;
    s.expertise.duration_s = d;
    s.expertise.roll_rad2 = (past_integral_[0] + e.roll_rad2 * e.duration_s) / d;
    s.expertise.pitch_rad2 = (past_integral_[1] + e.pitch_rad2 * e.duration_s) / d;
    s.expertise.thrust_n2 = (past_integral_[2] + e.thrust_n2 * e.duration_s) / d;
    s.expertise.acceleration_m2ps4 = (past_integral_[3] + e.acceleration_m2ps4 * e.duration_s) / d;
  }
  s.deepest_violation = 0.0;
  for (const ConstraintReport& r : s.constraints) {
    if (r.engaged && -r.min_h > s.deepest_violation) {
      s.deepest_violation = -r.min_h;
      s.deepest_constraint = r.name;
    }
  }
  // Ground truth: FlightMonitor's closest approach (position barriers only).
  s.truth_constraints.clear();
  if (truth_monitor_) {
    const FlightSummary& truth = truth_monitor_->summary();
    for (std::size_t i = 0; i < truth_barriers_.size(); ++i) {
      if (truth_barriers_[i].barrier.shape == BarrierShape::kHorizontalSpeed) continue;
      ConstraintReport r;
      r.name = truth.barriers[i].name;
      r.engaged = truth.barriers[i].engaged;
      if (r.engaged) r.min_h = truth.barriers[i].min_h_m;
      r.min_h_t_s = truth.barriers[i].min_h_time_s;
      r.time_in_violation_s = truth_violation_s_[i];
      s.truth_constraints.push_back(r);
    }
    s.truth_deepest_violation_m = truth.deepest_violation_m;
  }
  return s;
}

// ---------------------------------------------------------------------------------------------
// BagReplay
// ---------------------------------------------------------------------------------------------

struct BagReplay::Impl {
  ReplayOptions options;
  std::string error;
  bool loaded = false;

  std::vector<PoseSample> poses;
  std::vector<JoySample> joys;
  std::vector<StatusSample> statuses;
  std::vector<CmdSample> cmds;
  std::vector<TruthSample> truth;
  std::vector<ConfigSample> config_messages;
  std::vector<std::unique_ptr<NodeConfig>> configs;  ///< Distinct configurations.
  std::string config_source;
  std::vector<std::string> config_differences;
  std::vector<std::string> notes;
  long messages_read = 0;
  double read_s = 0.0;

  ReplayError fail(ReplayError kind, const std::string& message) {
    error = message;
    return kind;
  }
  void progress(double fraction) const {
    if (options.progress) options.progress(std::clamp(fraction, 0.0, 1.0));
  }

  ReplayError loadConfigFiles(YAML::Node* tree);
  ReplayError readBag(YAML::Node* recorded_tree);
  ReplayError loadConfigText(const std::string& text, const std::string& where, int* index);
  const NodeConfig& configAt(const ros::Time& bag_time) const;

  long locate(const std::vector<PoseSample>& v, std::uint32_t seq, long from,
              const ros::Time& near) const;
  long locate(const std::vector<JoySample>& v, std::uint32_t seq, long from,
              const ros::Time& near) const;

  /// Where a session's replay is in the recorded inputs.
  struct SessionInputs {
    long pose_cursor = -1;  ///< Index of the last pose fused.
    long joy_cursor = -1;   ///< Index of the last joy message taken.
    std::uint32_t poses_mirrored = 0;
    std::uint32_t joys_mirrored = 0;
    std::uint32_t last_joy_seq = 0;  ///< joy_seq of the previous status.
  };
  bool fusePoses(const StatusSample& s, NodeMirror* mirror, SessionInputs* in,
                 std::string* problem);
  long dropped_by_node_poses = 0;
  long dropped_by_node_joys = 0;
  long recorder_lost_joys = 0;  ///< Older joy messages of a tick the bag lacks.

  void runRecorded(const std::function<void(const ReplayRow&)>& on_row, ReplayReport* report);
  void runSynthesised(const std::function<void(const ReplayRow&)>& on_row, ReplayReport* report);
  void checkCmdVel(const std::vector<std::pair<ros::Time, geometry_msgs::Twist>>& replayed,
                   const std::vector<ReplayMismatch>& tick_of, ReplayComparison* comparison);
};

namespace {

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

template <typename Sample>
bool seqContiguous(const std::vector<Sample>& v, long first, long last) {
  for (long j = first + 1; j <= last; ++j) {
    if (v[j].seq != v[j - 1].seq + 1) return false;
  }
  return true;
}

bool isRegularFile(const std::string& path, std::string* why) {
  struct stat st;
  if (::stat(path.c_str(), &st) != 0) {
    *why = "no such file";
    return false;
  }
  if (!S_ISREG(st.st_mode)) {
    *why = "not a regular file";
    return false;
  }
  return true;
}

}  // namespace

long BagReplay::Impl::locate(const std::vector<PoseSample>& v, std::uint32_t seq, long from,
                             const ros::Time& near) const {
  return locateSeq(v, seq, from, near);
}

long BagReplay::Impl::locate(const std::vector<JoySample>& v, std::uint32_t seq, long from,
                             const ros::Time& near) const {
  return locateSeq(v, seq, from, near);
}

ReplayError BagReplay::Impl::loadConfigText(const std::string& text, const std::string& where,
                                            int* index) {
  YAML::Node tree;
  try {
    tree = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    return fail(ReplayError::kBadConfig, where + ": not valid YAML: " + e.what());
  }
  auto config = std::make_unique<NodeConfig>();
  const std::vector<std::string> errors = loadNodeConfig(tree, config.get());
  if (!errors.empty()) {
    std::string message = where + ": " + std::to_string(errors.size()) + " bad parameter(s):";
    for (const std::string& e : errors) message += "\n  " + e;
    return fail(ReplayError::kBadConfig, message);
  }
  if (config->pose_from_tf) {
    return fail(ReplayError::kUnsupported,
                where +
                    ": node.pose_source is tf; the replay reads poses from a "
                    "geometry_msgs/PoseStamped topic (record one, or replay with --config "
                    "files that set pose_source: topic)");
  }
  if (!configs.empty()) {
    std::vector<std::string> a, b;
    for (const NamedBarrier& nb : configs.front()->rectifier.barriers) a.push_back(nb.name);
    for (const NamedBarrier& nb : config->rectifier.barriers) b.push_back(nb.name);
    if (a != b) {
      return fail(ReplayError::kUnsupported,
                  where +
                      ": the node restarted with other constraints than at the start of the "
                      "bag; split the bag (rosbag filter) and replay each part");
    }
  }
  configs.push_back(std::move(config));
  *index = static_cast<int>(configs.size()) - 1;
  return ReplayError::kNone;
}

ReplayError BagReplay::Impl::loadConfigFiles(YAML::Node* tree) {
  YAML::Node merged(YAML::NodeType::Map);
  for (const std::string& path : options.config_files) {
    std::string why;
    if (!isRegularFile(path, &why)) {
      return fail(ReplayError::kMissingFile, path + ": " + why + " (--config)");
    }
    YAML::Node file;
    if (!loadYamlFile(path, &file, &why)) return fail(ReplayError::kBadConfig, why);
    if (file.IsNull()) continue;
    if (!file.IsMap()) {
      return fail(ReplayError::kBadConfig, path + ": must be a map of parameters (--config)");
    }
    merged = mergeYaml(merged, file);
  }
  *tree = merged;
  return ReplayError::kNone;
}

ReplayError BagReplay::Impl::readBag(YAML::Node* recorded_tree) {
  const Clock::time_point start = Clock::now();
  std::string why;
  if (!isRegularFile(options.bag_path, &why)) {
    return fail(ReplayError::kMissingFile, options.bag_path + ": " + why);
  }
  rosbag::Bag bag;
  try {
    bag.open(options.bag_path, rosbag::bagmode::Read);
  } catch (const rosbag::BagUnindexedException& e) {
    return fail(ReplayError::kCorruptBag,
                options.bag_path +
                    ": not a readable bag: it has no index (a recording that was cut off); "
                    "`rosbag reindex` may recover it");
  } catch (const rosbag::BagException& e) {
    return fail(ReplayError::kCorruptBag,
                options.bag_path + ": not a readable bag (" + e.what() +
                    "); if the recording was cut off, `rosbag reindex` may recover it");
  }

  std::map<std::string, TopicInfo> topics;
  try {
    rosbag::View all(bag);
    for (const rosbag::ConnectionInfo* c : all.getConnections()) {
      topics[c->topic] = TopicInfo{c->datatype, c->md5sum};
    }
  } catch (const rosbag::BagException& e) {
    return fail(ReplayError::kCorruptBag,
                options.bag_path + ": not a readable bag (" + e.what() + ")");
  }
  auto topicList = [&topics]() {
    std::string list;
    for (const auto& t : topics) list += (list.empty() ? "" : ", ") + t.first;
    return list.empty() ? std::string("none") : list;
  };
  struct Wanted {
    const std::string* name;
    const char* option;
    bool required;
    TopicInfo type;
  };
  const Wanted wanted[] = {
      {&options.joy_topic, "--joy-topic", true, typeOf<sensor_msgs::Joy>()},
      {&options.pose_topic, "--pose-topic", true, typeOf<geometry_msgs::PoseStamped>()},
      {&options.status_topic, "--status-topic", false, typeOf<cbf_teleop::RectifierStatus>()},
      {&options.config_topic, "--config-topic", false, typeOf<std_msgs::String>()},
      {&options.cmd_topic, "--cmd-topic", false, typeOf<geometry_msgs::Twist>()},
      {&options.truth_topic, "--truth-topic", false, typeOf<nav_msgs::Odometry>()},
  };
  std::vector<std::string> query;
  for (const Wanted& w : wanted) {
    if (w.name->empty()) {
      if (w.required) {
        return fail(ReplayError::kMissingTopic, std::string(w.option) + " must not be empty");
      }
      continue;
    }
    const auto it = topics.find(*w.name);
    if (it == topics.end()) {
      if (w.required) {
        return fail(ReplayError::kMissingTopic,
                    options.bag_path + ": no topic " + *w.name + " (" + w.type.datatype +
                        ") in the bag (it has: " + topicList() + "); name it with " + w.option);
      }
      continue;
    }
    const TopicInfo& got = it->second;
    if (got.datatype != w.type.datatype) {
      return fail(ReplayError::kWrongType, options.bag_path + ": topic " + *w.name + " is " +
                                               got.datatype + ", expected " + w.type.datatype +
                                               " (" + w.option + ")");
    }
    if (got.md5sum != w.type.md5sum && got.md5sum != "*") {
      std::string message = options.bag_path + ": topic " + *w.name +
                            " was recorded with another "
                            "definition of " +
                            got.datatype + " (md5 " + got.md5sum + ", this build reads " +
                            w.type.md5sum + ")";
      if (w.name == &options.status_topic) {
        message +=
            ": a bag from another version of cbf_teleop. Exact replay needs this version's "
            "status (tick, poses_fused, joy_seq, ...); pass --status-topic '' (and --config) "
            "to replay it without comparing";
      }
      return fail(ReplayError::kWrongType, message);
    }
    query.push_back(*w.name);
  }

  std::vector<std::pair<ros::Time, std::string>> config_texts;
  try {
    rosbag::View view(bag, rosbag::TopicQuery(query));
    const double begin = view.getBeginTime().toSec();
    const double span = std::max(1e-9, view.getEndTime().toSec() - begin);
    long count = 0;
    for (const rosbag::MessageInstance& m : view) {
      ++count;
      const std::string& topic = m.getTopic();
      const ros::Time bag_time = m.getTime();
      if (topic == options.pose_topic) {
        const auto msg = m.instantiate<geometry_msgs::PoseStamped>();
        if (!msg) return fail(ReplayError::kWrongType, topic + ": not a PoseStamped");
        PoseSample p;
        p.bag_time = bag_time;
        p.stamp = msg->header.stamp;
        p.seq = msg->header.seq;
        p.position_m = toEigen(msg->pose.position);
        p.orientation = toEigen(msg->pose.orientation);
        poses.push_back(p);
      } else if (topic == options.joy_topic) {
        const auto msg = m.instantiate<sensor_msgs::Joy>();
        if (!msg) return fail(ReplayError::kWrongType, topic + ": not a Joy");
        JoySample j;
        j.bag_time = bag_time;
        j.stamp = msg->header.stamp;
        j.seq = msg->header.seq;
        j.axes = msg->axes;
        j.buttons = msg->buttons;
        joys.push_back(std::move(j));
      } else if (topic == options.status_topic) {
        const auto msg = m.instantiate<cbf_teleop::RectifierStatus>();
        if (!msg) return fail(ReplayError::kWrongType, topic + ": not a RectifierStatus");
        StatusSample s;
        s.bag_time = bag_time;
        s.stamp = msg->header.stamp;
        s.tick = msg->tick;
        s.poses_fused = msg->poses_fused;
        s.pose_seq = msg->pose_seq;
        s.joy_received = msg->joy_received;
        s.joy_received_this_tick = msg->joy_received_this_tick;
        s.joy_seq = msg->joy_seq;
        s.joy_receive_stamp = msg->joy_receive_stamp;
        s.mode = msg->mode;
        s.estimator_initialized = msg->estimator_initialized;
        s.state.position_m = Eigen::Vector3d(msg->position.x, msg->position.y, msg->position.z);
        s.state.velocity_mps = Eigen::Vector3d(msg->velocity.x, msg->velocity.y, msg->velocity.z);
        s.state.yaw_rad = msg->yaw_rad;
        s.state.tilt_rad = msg->tilt_rad;
        s.pose_age_s = msg->pose_age_s;
        s.command =
            CrazyflieCommand{msg->roll_rad, msg->pitch_rad, msg->yaw_rate_radps, msg->thrust_pwm};
        s.expertise.roll_rad2 = msg->expertise_roll_rad2;
        s.expertise.pitch_rad2 = msg->expertise_pitch_rad2;
        s.expertise.thrust_n2 = msg->expertise_thrust_n2;
        s.expertise.acceleration_m2ps4 = msg->expertise_acceleration_m2ps4;
        s.expertise.duration_s = msg->expertise_duration_s;
        statuses.push_back(s);
      } else if (topic == options.config_topic) {
        const auto msg = m.instantiate<std_msgs::String>();
        if (!msg) return fail(ReplayError::kWrongType, topic + ": not a String");
        if (config_texts.empty() || config_texts.back().second != msg->data) {
          config_texts.emplace_back(bag_time, msg->data);
        }
      } else if (topic == options.cmd_topic) {
        const auto msg = m.instantiate<geometry_msgs::Twist>();
        if (!msg) return fail(ReplayError::kWrongType, topic + ": not a Twist");
        cmds.push_back(CmdSample{bag_time, *msg});
      } else if (topic == options.truth_topic) {
        const auto msg = m.instantiate<nav_msgs::Odometry>();
        if (!msg) return fail(ReplayError::kWrongType, topic + ": not an Odometry");
        truth.push_back(TruthSample{msg->header.stamp.toSec(), toEigen(msg->pose.pose.position)});
      }
      if ((count & 1023) == 0) progress(0.5 * (bag_time.toSec() - begin) / span);
    }
    messages_read = count;
  } catch (const rosbag::BagException& e) {
    return fail(ReplayError::kCorruptBag, options.bag_path + ": unreadable after " +
                                              std::to_string(messages_read) + " messages (" +
                                              e.what() + ")");
  } catch (const ros::Exception& e) {
    return fail(ReplayError::kCorruptBag, options.bag_path + ": unreadable (" + e.what() + ")");
  }
  bag.close();
  std::stable_sort(truth.begin(), truth.end(), [](const TruthSample& a, const TruthSample& b) {
    return a.stamp_s < b.stamp_s;
  });
  read_s = secondsSince(start);
  progress(0.5);

  for (const auto& text : config_texts) {
    int index = 0;
    if (options.config_files.empty()) {
      const ReplayError e =
          loadConfigText(text.second, options.bag_path + " (" + options.config_topic + ")", &index);
      if (e != ReplayError::kNone) return e;
      config_messages.push_back(ConfigSample{text.first, index});
    }
  }
  if (!config_texts.empty() && recorded_tree != nullptr) {
    try {
      *recorded_tree = YAML::Load(config_texts.front().second);
    } catch (const YAML::Exception&) {
      *recorded_tree = YAML::Node();
    }
  }
  if (config_texts.size() > 1 && options.config_files.empty()) {
    notes.push_back(std::to_string(config_texts.size()) +
                    " different configurations were recorded; each session uses the latest one "
                    "published before it");
  }
  return ReplayError::kNone;
}

const NodeConfig& BagReplay::Impl::configAt(const ros::Time& bag_time) const {
  if (config_messages.empty()) return *configs.front();
  int index = config_messages.front().index;
  for (const ConfigSample& c : config_messages) {
    // The latched message reaches the recorder about when the node's first statuses do.
    if (c.bag_time.toSec() <= bag_time.toSec() + 1.0) index = c.index;
  }
  return *configs[index];
}

BagReplay::BagReplay(ReplayOptions options) : impl_(std::make_unique<Impl>()) {
  impl_->options = std::move(options);
}

BagReplay::~BagReplay() = default;

const std::string& BagReplay::errorMessage() const { return impl_->error; }
const NodeConfig& BagReplay::config() const { return *impl_->configs.front(); }
bool BagReplay::hasStatus() const { return !impl_->statuses.empty(); }
bool BagReplay::hasTruth() const { return !impl_->truth.empty(); }

std::vector<std::string> BagReplay::barrierNames() const {
  std::vector<std::string> names;
  for (const NamedBarrier& b : config().rectifier.barriers) names.push_back(b.name);
  return names;
}

ReplayError BagReplay::load() {
  Impl& d = *impl_;
  YAML::Node files_tree;
  if (!d.options.config_files.empty()) {
    const ReplayError e = d.loadConfigFiles(&files_tree);
    if (e != ReplayError::kNone) return e;
  }
  YAML::Node recorded_tree;
  const ReplayError e = d.readBag(&recorded_tree);
  if (e != ReplayError::kNone) return e;
  if (!d.options.config_files.empty()) {
    std::string files;
    for (const std::string& f : d.options.config_files) files += (files.empty() ? "" : " ") + f;
    d.config_source = files;
    YAML::Emitter emitter;
    emitter << files_tree;
    int index = 0;
    const ReplayError ce = d.loadConfigText(emitter.c_str(), "--config " + files, &index);
    if (ce != ReplayError::kNone) return ce;
    if (recorded_tree.IsDefined() && !recorded_tree.IsNull()) {
      yamlDifferences(recorded_tree, files_tree, "", &d.config_differences);
    }
  } else {
    if (d.configs.empty()) {
      return d.fail(ReplayError::kBadConfig,
                    d.options.bag_path + ": no configuration: the bag has no " +
                        (d.options.config_topic.empty() ? std::string("config topic")
                                                        : d.options.config_topic) +
                        " (std_msgs/String, latched by rectifier_node); give the parameter "
                        "files with --config");
    }
    d.config_source = "bag (" + d.options.config_topic + ")";
  }
  d.loaded = true;
  return ReplayError::kNone;
}

void BagReplay::Impl::runSynthesised(const std::function<void(const ReplayRow&)>& on_row,
                                     ReplayReport* report) {
  const NodeConfig& config = *configs.front();
  report->state_source = "estimator, ticks synthesised at node.rate_hz";
  report->comparison.message = "no recorded commands to compare";
  if (!cmds.empty()) {
    notes.push_back(
        "cmd_vel is in the bag, but without the node's ~status its messages cannot be matched "
        "to ticks");
  }
  notes.push_back("no " + options.status_topic +
                  " in the bag: ticks synthesised at node.rate_hz from the first message, each "
                  "using the inputs the recorder had received by then");
  double begin = std::numeric_limits<double>::infinity();
  double end = -begin;
  if (!poses.empty()) {
    begin = std::min(begin, poses.front().bag_time.toSec());
    end = std::max(end, poses.back().bag_time.toSec());
  }
  if (!joys.empty()) {
    begin = std::min(begin, joys.front().bag_time.toSec());
    end = std::max(end, joys.back().bag_time.toSec());
  }
  if (!(end >= begin)) return;
  const ros::Time t0(begin);
  const double period = 1.0 / config.rate_hz;
  const long num_ticks = static_cast<long>(std::floor((end - begin) / period)) + 1;

  NodeMirror mirror(config);
  FlightAnalyzer analyzer(
      [&config]() {
        std::vector<std::string> n;
        for (const NamedBarrier& b : config.rectifier.barriers) n.push_back(b.name);
        return n;
      }(),
      truth.empty() ? std::vector<NamedBarrier>() : config.rectifier.barriers);
  std::size_t pose_i = 0, joy_i = 0, truth_i = 0;
  ReplayRow row;
  for (long k = 0; k < num_ticks; ++k) {
    const ros::Time now = t0 + ros::Duration(static_cast<double>(k) * period);
    while (pose_i < poses.size() && poses[pose_i].bag_time <= now) mirror.fusePose(poses[pose_i++]);
    while (joy_i < joys.size() && joys[joy_i].bag_time <= now) {
      mirror.receiveJoy(joys[joy_i], joys[joy_i].bag_time);
      ++joy_i;
    }
    mirror.step(now, nullptr, &row);
    row.index = k;
    row.tick = static_cast<std::uint32_t>(k);
    row.t_s = now.toSec() - begin;
    while (truth_i + 1 < truth.size() && truth[truth_i + 1].stamp_s <= now.toSec()) ++truth_i;
    row.has_truth = !truth.empty() && truth[truth_i].stamp_s <= now.toSec();
    if (row.has_truth) row.truth_position_m = truth[truth_i].position_m;
    row.matches = -1;
    analyzer.add(row);
    if (on_row) on_row(row);
    if ((k & 255) == 0) progress(0.5 + 0.5 * static_cast<double>(k) / num_ticks);
  }
  report->summary = analyzer.summary();
}

bool BagReplay::Impl::fusePoses(const StatusSample& s, NodeMirror* mirror, SessionInputs* in,
                                std::string* problem) {
  if (s.poses_fused < in->poses_mirrored) {
    *problem = "the node's pose counter went back at tick " + std::to_string(s.tick);
    in->poses_mirrored = s.poses_fused;
    return false;
  }
  const long n = static_cast<long>(s.poses_fused - in->poses_mirrored);
  if (n == 0) return true;
  const long last = locate(poses, s.pose_seq, in->pose_cursor + 1, s.bag_time);
  const long first = last - n + 1;
  if (last < 0 || first < 0 || first <= in->pose_cursor || !seqContiguous(poses, first, last)) {
    *problem = "the bag lacks pose(s) the node fused at tick " + std::to_string(s.tick) +
               " (up to seq " + std::to_string(s.pose_seq) + ")";
    in->poses_mirrored = s.poses_fused;
    if (last >= 0) in->pose_cursor = last;
    return false;
  }
  // More poses in the bag than the node fused: its subscriber queue dropped the oldest ones
  // while it was stalled, as roscpp does; skip the same.
  if (in->poses_mirrored > 0 && first > in->pose_cursor + 1) {
    dropped_by_node_poses += first - in->pose_cursor - 1;
  }
  for (long j = first; j <= last; ++j) mirror->fusePose(poses[j]);
  in->pose_cursor = last;
  in->poses_mirrored = s.poses_fused;
  return true;
}

void BagReplay::Impl::runRecorded(const std::function<void(const ReplayRow&)>& on_row,
                                  ReplayReport* report) {
  ReplayComparison& cmp = report->comparison;
  cmp.has_recording = true;
  const std::vector<NamedBarrier>& barriers0 = configs.front()->rectifier.barriers;
  std::vector<std::string> names;
  for (const NamedBarrier& b : barriers0) names.push_back(b.name);
  FlightAnalyzer analyzer(names, truth.empty() ? std::vector<NamedBarrier>() : barriers0);

  std::vector<std::pair<ros::Time, geometry_msgs::Twist>> replayed_cmds;
  std::vector<ReplayMismatch> replayed_where;  // row identity of each replayed_cmds entry
  long index = 0;
  double first_stamp = std::numeric_limits<double>::quiet_NaN();
  std::size_t truth_i = 0;
  std::vector<std::string> sources;
  bool tick_mismatch = false;
  ReplayRow row;

  auto mismatch = [&](const std::string& field, const std::string& recorded,
                      const std::string& replayed, std::uint32_t tick, double stamp_s) {
    tick_mismatch = true;
    if (cmp.has_mismatch) return;
    cmp.has_mismatch = true;
    cmp.first.index = index;
    cmp.first.tick = tick;
    cmp.first.stamp_s = stamp_s;
    cmp.first.t_s = std::isfinite(first_stamp) ? stamp_s - first_stamp : 0.0;
    cmp.first.field = field;
    cmp.first.recorded = recorded;
    cmp.first.replayed = replayed;
  };

  std::size_t k = 0;
  long session = 0;
  while (k < statuses.size()) {
    std::size_t end = k + 1;
    while (end < statuses.size() && statuses[end].tick > statuses[end - 1].tick) ++end;
    const NodeConfig& config = configAt(statuses[k].bag_time);
    if (session > 0) {
      notes.push_back("the node restarted (tick counter back to " +
                      std::to_string(statuses[k].tick) + ") at stamp " +
                      num(statuses[k].stamp.toSec()) + ": a new session from fresh objects");
    }
    ++session;
    NodeMirror mirror(config);
    SessionInputs in;

    // The estimator can be re-run if the bag has every pose the node fused up to the first
    // tick that fused any.
    bool use_estimator = options.state_source != ReplayOptions::StateSource::kRecorded;
    if (options.state_source == ReplayOptions::StateSource::kAuto) {
      std::size_t f = k;
      while (f < end && statuses[f].poses_fused == 0) ++f;
      if (f < end) {
        const StatusSample& sf = statuses[f];
        const long last = locate(poses, sf.pose_seq, 0, sf.bag_time);
        const long first = last - static_cast<long>(sf.poses_fused) + 1;
        use_estimator = last >= 0 && first >= 0 && seqContiguous(poses, first, last);
        if (!use_estimator) {
          notes.push_back(
              "the bag lacks poses the node fused by tick " + std::to_string(sf.tick) +
              " (the recorder started after the mocap): the rectifier is replayed on the "
              "estimate the node recorded, and the estimator's parameters are not checked");
        }
      }
    }

    bool synced = false;
    std::uint32_t previous_tick = 0;
    long skipped = 0;
    std::uint32_t skipped_from = 0;
    std::string skip_reason;
    auto skip = [&](const StatusSample& s, const std::string& reason) {
      if (skipped == 0) {
        skipped_from = s.tick;
        skip_reason = reason;
      }
      ++skipped;
    };
    auto flushSkipped = [&]() {
      if (skipped == 0) return;
      notes.push_back(std::to_string(skipped) + " recorded tick(s) from tick " +
                      std::to_string(skipped_from) + " skipped: " + skip_reason);
      report->skipped_ticks += skipped;
      skipped = 0;
    };

    for (std::size_t i = k; i < end; ++i) {
      const StatusSample& s = statuses[i];
      const FlightMode recorded_mode = static_cast<FlightMode>(s.mode);
      const bool disarmed = recorded_mode == FlightMode::kDisarmed;
      tick_mismatch = false;
      if (synced && s.tick != previous_tick + 1) {
        if (!disarmed) {
          mismatch("ticks", "tick " + std::to_string(s.tick),
                   "tick " + std::to_string(previous_tick + 1) + " (ticks missing from the bag)",
                   s.tick, s.stamp.toSec());
          ++cmp.ticks_mismatched;
        }
        notes.push_back("ticks " + std::to_string(previous_tick + 1) + ".." +
                        std::to_string(s.tick - 1) + " are not in the bag");
        synced = false;
      }
      previous_tick = s.tick;

      // Poses: by the node's count, whether synchronised or not (the estimator needs them all).
      if (use_estimator) {
        std::string problem;
        if (!fusePoses(s, &mirror, &in, &problem)) {
          if (options.state_source == ReplayOptions::StateSource::kEstimator) {
            mismatch("inputs.pose", problem, "--state-source estimator", s.tick, s.stamp.toSec());
          } else {
            use_estimator = false;
            notes.push_back(problem +
                            ": from there on the rectifier is replayed on the "
                            "estimate the node recorded");
          }
        }
      }

      // This tick's joystick messages: the joy_received_this_tick ones the node got since the
      // previous tick, the newest with header.seq joy_seq. A publisher with a queue of 1 drops
      // messages per subscriber under load, so the node and the recorder may each miss some;
      // the command depends on the newest (the latest reading) and on the buttons OR-ed over
      // the others.
      const long m = s.joy_received_this_tick;
      long first = in.joy_cursor + 1, last = in.joy_cursor;
      bool joy_ok = true;  // the newest is in the bag (and the node's counters agree)
      if (m > 0) {
        last = locate(joys, s.joy_seq, synced ? in.joy_cursor + 1 : 0, s.bag_time);
        joy_ok = last >= 0;
        if (joy_ok) {
          first = last;
          long count = 1;
          const bool bounded = synced && in.joys_mirrored > 0;
          while (count < m && first - 1 > (synced ? in.joy_cursor : -1) &&
                 joys[first - 1].seq < joys[first].seq &&
                 (!bounded || joys[first - 1].seq > in.last_joy_seq)) {
            --first;
            ++count;
          }
          recorder_lost_joys += m - count;
        }
      }
      if (synced && s.joy_received - in.joys_mirrored != s.joy_received_this_tick) joy_ok = false;

      if (!synced) {
        if (s.tick != 0 && !disarmed) {
          skip(s, std::string("the node was ") + toString(recorded_mode) +
                      " and its state cannot be rebuilt before it is seen disarmed");
          continue;
        }
        if (!joy_ok) {
          skip(s, "joystick messages the node received then are not in the bag");
          continue;
        }
        // A DISARMED tick of a running node: a fresh supervisor given the node's latest valid
        // joystick reading from before this tick (for the arm button's edge).
        long preroll = -1;
        const long earlier = static_cast<long>(s.joy_received) - m;
        if (s.tick != 0 && earlier > 0) {
          long j = m > 0 ? first - 1 : locate(joys, s.joy_seq, 0, s.bag_time);
          for (long n = 0; j >= 0 && n < earlier; --j, ++n) {
            const JoystickReading r = mapJoystick(
                config.joystick, joys[j].axes.data(), static_cast<int>(joys[j].axes.size()),
                joys[j].buttons.data(), static_cast<int>(joys[j].buttons.size()));
            if (r.valid) {
              preroll = j;
              break;
            }
          }
          if (preroll < 0) {
            skip(s, "the joystick messages the node had before are not in the bag");
            continue;
          }
        }
        flushSkipped();
        if (s.tick != 0) {
          mirror.resetSupervisor();
          if (preroll >= 0) {
            const JoySample& p = joys[preroll];
            mirror.preRoll(
                s.stamp,
                mapJoystick(config.joystick, p.axes.data(), static_cast<int>(p.axes.size()),
                            p.buttons.data(), static_cast<int>(p.buttons.size())),
                s.joy_receive_stamp);
          }
          mirror.setJoyReceiveTime(s.joy_receive_stamp);
        }
        if (m == 0 && s.joy_received > 0) {
          const long at = locate(joys, s.joy_seq, 0, s.bag_time);
          if (at >= 0) last = at;
        }
        in.joy_cursor = first - 1;
        synced = true;
      } else if (!joy_ok) {
        if (disarmed) {
          // Nothing flies on it; rebuild the state at the next disarmed tick that can be.
          synced = false;
          skip(s, "joystick messages the node received then are not in the bag");
          if (last >= 0) in.joy_cursor = std::max(in.joy_cursor, last);
          continue;
        }
        mismatch("inputs.joy",
                 std::to_string(m) + " joy message(s) up to seq " + std::to_string(s.joy_seq),
                 "its newest is not in the bag", s.tick, s.stamp.toSec());
      }
      if (m > 0 && last >= 0) {
        if (in.joys_mirrored > 0 && first > in.joy_cursor + 1) {
          dropped_by_node_joys += first - in.joy_cursor - 1;
        }
        for (long j = std::max(first, in.joy_cursor + 1); j <= last; ++j) {
          mirror.receiveJoy(joys[j], s.joy_receive_stamp);
        }
      }
      if (last >= 0) in.joy_cursor = std::max(in.joy_cursor, last);
      in.joys_mirrored = s.joy_received;
      in.last_joy_seq = s.joy_seq;

      const GivenEstimate recorded{s.estimator_initialized, s.pose_age_s, s.state};
      mirror.step(s.stamp, use_estimator ? nullptr : &recorded, &row);
      if (!std::isfinite(first_stamp)) first_stamp = row.stamp_s;
      row.index = index;
      row.tick = s.tick;
      row.t_s = row.stamp_s - first_stamp;
      while (truth_i + 1 < truth.size() && truth[truth_i + 1].stamp_s <= row.stamp_s) ++truth_i;
      row.has_truth = !truth.empty() && truth[truth_i].stamp_s <= row.stamp_s;
      if (row.has_truth) row.truth_position_m = truth[truth_i].position_m;

      // Compare: the estimate (when re-run), the mode, the command.
      const std::uint32_t tick = s.tick;
      const double stamp = s.stamp.toSec();
      if (use_estimator) {
        if (row.estimator_initialized != s.estimator_initialized) {
          mismatch("state.initialized", s.estimator_initialized ? "true" : "false",
                   row.estimator_initialized ? "true" : "false", tick, stamp);
        }
        const double rec[8] = {s.state.position_m.x(),   s.state.position_m.y(),
                               s.state.position_m.z(),   s.state.velocity_mps.x(),
                               s.state.velocity_mps.y(), s.state.velocity_mps.z(),
                               s.state.yaw_rad,          s.state.tilt_rad};
        const double rep[8] = {row.state.position_m.x(),   row.state.position_m.y(),
                               row.state.position_m.z(),   row.state.velocity_mps.x(),
                               row.state.velocity_mps.y(), row.state.velocity_mps.z(),
                               row.state.yaw_rad,          row.state.tilt_rad};
        static const char* const kStateFields[8] = {"state.position_m.x",   "state.position_m.y",
                                                    "state.position_m.z",   "state.velocity_mps.x",
                                                    "state.velocity_mps.y", "state.velocity_mps.z",
                                                    "state.yaw_rad",        "state.tilt_rad"};
        for (int f = 0; f < 8; ++f) {
          if (!sameBits(rec[f], rep[f])) {
            mismatch(kStateFields[f], num(rec[f]), num(rep[f]), tick, stamp);
          }
        }
      }
      if (static_cast<std::uint8_t>(row.mode) != s.mode) {
        mismatch("mode", modeName(s.mode), toString(row.mode), tick, stamp);
      }
      const double crec[4] = {s.command.roll_rad, s.command.pitch_rad, s.command.yaw_rate_radps,
                              s.command.thrust_pwm};
      const double crep[4] = {row.command.roll_rad, row.command.pitch_rad,
                              row.command.yaw_rate_radps, row.command.thrust_pwm};
      static const char* const kCommandFields[4] = {"command.roll_rad", "command.pitch_rad",
                                                    "command.yaw_rate_radps", "command.thrust_pwm"};
      for (int f = 0; f < 4; ++f) {
        if (!sameBits(crec[f], crep[f])) {
          mismatch(kCommandFields[f], num(crec[f]), num(crep[f]), tick, stamp);
        }
      }
      ++cmp.ticks_compared;
      if (tick_mismatch) ++cmp.ticks_mismatched;
      row.matches = tick_mismatch ? 0 : 1;
      if (recorded_mode == FlightMode::kArmed) {
        cmp.has_recorded_expertise = true;
        cmp.recorded_expertise = s.expertise;
      }

      replayed_cmds.emplace_back(s.bag_time, toTwist(row.command));
      ReplayMismatch where;
      where.index = index;
      where.tick = tick;
      where.stamp_s = stamp;
      where.t_s = row.t_s;
      replayed_where.push_back(where);
      analyzer.add(row);
      if (on_row) on_row(row);
      ++index;
      if ((i & 255) == 0) progress(0.5 + 0.5 * static_cast<double>(i) / statuses.size());
    }
    flushSkipped();
    sources.push_back(use_estimator ? "estimator" : "recorded");
    k = end;
  }
  if (recorder_lost_joys > 0) {
    notes.push_back("the bag lacks " + std::to_string(recorder_lost_joys) +
                    " joy message(s) the node received together with a newer one (dropped by "
                    "the publisher's queue towards the recorder); the node OR-ed their buttons, "
                    "the replay ORs those it has");
  }
  if (dropped_by_node_poses > 0 || dropped_by_node_joys > 0) {
    notes.push_back("the node's subscriber queues dropped " +
                    std::to_string(dropped_by_node_poses) + " pose and " +
                    std::to_string(dropped_by_node_joys) +
                    " joy message(s) that are in the bag (it was stalled, or the publisher's "
                    "queue dropped them); the replay skips the same");
  }
  report->state_source = sources.empty() ? "none" : sources.front();
  for (const std::string& s : sources) {
    if (s != report->state_source) report->state_source = "mixed (per session)";
  }
  checkCmdVel(replayed_cmds, replayed_where, &cmp);
  if (cmp.ticks_compared == 0) {
    cmp.message = "no recorded tick could be replayed";
  } else {
    cmp.message = cmp.has_mismatch ? "mismatch" : "reproduced bit for bit";
  }
  report->summary = analyzer.summary();
}

void BagReplay::Impl::checkCmdVel(
    const std::vector<std::pair<ros::Time, geometry_msgs::Twist>>& replayed,
    const std::vector<ReplayMismatch>& where, ReplayComparison* cmp) {
  if (replayed.empty() || cmds.empty()) return;
  const double w = options.cmd_match_window_s;
  const double first = replayed.front().first.toSec();
  const double last = replayed.back().first.toSec();
  for (const CmdSample& c : cmds) {
    const double t = c.bag_time.toSec();
    // cmd_vel of tick k is published just before its status: those of skipped ticks before
    // the first replayed one are left out.
    if (t < first - 1e-3 || t > last + w) continue;
    ++cmp->cmd_vel_checked;
    auto lo = std::lower_bound(replayed.begin(), replayed.end(), t - w,
                               [](const std::pair<ros::Time, geometry_msgs::Twist>& a, double v) {
                                 return a.first.toSec() < v;
                               });
    bool found = false;
    auto nearest = lo;
    double nearest_dt = std::numeric_limits<double>::infinity();
    for (auto it = lo; it != replayed.end() && it->first.toSec() <= t + w; ++it) {
      const double dt = std::fabs(it->first.toSec() - t);
      if (dt < nearest_dt) {
        nearest_dt = dt;
        nearest = it;
      }
      if (sameTwist(it->second, c.twist)) {
        found = true;
        break;
      }
    }
    if (found) {
      ++cmp->cmd_vel_matched;
    } else if (!cmp->has_mismatch) {
      const auto i = nearest == replayed.end() ? replayed.size() - 1 : nearest - replayed.begin();
      cmp->has_mismatch = true;
      cmp->first = where[i];
      cmp->first.field = "cmd_vel";
      cmp->first.recorded = twistText(c.twist);
      cmp->first.replayed = twistText(replayed[i].second) + " (the nearest tick)";
    }
  }
}

ReplayReport BagReplay::run(const std::function<void(const ReplayRow&)>& on_row) {
  Impl& d = *impl_;
  ReplayReport report;
  const Clock::time_point start = Clock::now();
  report.config_source = d.config_source;
  report.config_differences = d.config_differences;
  report.scenario = config().rectifier.scenario_name;
  report.messages_read = d.messages_read;
  report.read_s = d.read_s;
  if (d.statuses.empty()) {
    d.runSynthesised(on_row, &report);
  } else {
    d.runRecorded(on_row, &report);
  }
  if (!d.config_differences.empty()) {
    d.notes.push_back("--config differs from the configuration recorded in the bag (" +
                      std::to_string(d.config_differences.size()) + " key(s), see " +
                      "config_differences)");
  }
  report.notes = d.notes;
  report.replay_s = secondsSince(start);
  d.progress(1.0);
  return report;
}

// ---------------------------------------------------------------------------------------------
// Output
// ---------------------------------------------------------------------------------------------

namespace {

void put(std::ostream& out, double v) {
  char text[40];
  if (std::isnan(v)) {
    out << "nan";
    return;
  }
  std::snprintf(text, sizeof(text), "%.17g", v);
  out << text;
}

}  // namespace

void writeReplayCsvHeader(std::ostream& out, const std::vector<std::string>& names, bool truth) {
  out << "tick,stamp_s,t_s,mode,estimator_initialized,x_m,y_m,z_m,vx_mps,vy_mps,vz_mps,yaw_rad,"
         "tilt_rad,pose_age_s,pilot_roll_rad,pilot_pitch_rad,pilot_yaw_rate_radps,"
         "pilot_thrust_pwm,pilot_thrust_n,roll_rad,pitch_rad,yaw_rate_radps,thrust_pwm,thrust_n,"
         "u_x_mps2,u_y_mps2,u_z_mps2,u_hat_x_mps2,u_hat_y_mps2,u_hat_z_mps2,rectified,"
         "overridden,qp_status,qp_iterations,qp_relaxation_mps2,active_set";
  for (const std::string& n : names) out << ",h_" << n;
  for (const std::string& n : names) out << ",active_" << n;
  if (truth) out << ",truth_x_m,truth_y_m,truth_z_m";
  out << ",match\n";
}

void writeReplayCsvRow(std::ostream& out, const ReplayRow& row,
                       const std::vector<std::string>& names, bool truth) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const RectifierResult& r = row.result;
  const bool s = row.estimator_initialized;
  out << row.tick << ',';
  put(out, row.stamp_s);
  out << ',';
  put(out, row.t_s);
  out << ',' << toString(row.mode) << ',' << (s ? 1 : 0);
  const double state[9] = {
      row.state.position_m.x(),   row.state.position_m.y(),   row.state.position_m.z(),
      row.state.velocity_mps.x(), row.state.velocity_mps.y(), row.state.velocity_mps.z(),
      row.state.yaw_rad,          row.state.tilt_rad,         row.pose_age_s};
  for (int i = 0; i < 9; ++i) {
    out << ',';
    put(out, s || i == 8 ? state[i] : nan);
  }
  const double commands[10] = {row.pilot.roll_rad,       row.pilot.pitch_rad,
                               row.pilot.yaw_rate_radps, row.pilot.thrust_pwm,
                               row.pilot_thrust_n,       row.command.roll_rad,
                               row.command.pitch_rad,    row.command.yaw_rate_radps,
                               row.command.thrust_pwm,   row.command_thrust_n};
  for (double v : commands) {
    out << ',';
    put(out, v);
  }
  const double u[6] = {r.u_mps2.x(),     r.u_mps2.y(),     r.u_mps2.z(),
                       r.u_hat_mps2.x(), r.u_hat_mps2.y(), r.u_hat_mps2.z()};
  for (double v : u) {
    out << ',';
    put(out, row.rectified ? v : nan);
  }
  out << ',' << (row.rectified ? 1 : 0) << ',' << (row.rectified && r.overridden ? 1 : 0) << ','
      << (row.rectified ? toString(r.qp.status) : "not_run") << ','
      << (row.rectified ? r.qp.iterations : 0) << ',';
  put(out, row.rectified ? r.qp.relaxation : 0.0);
  out << ',';
  bool first = true;
  for (std::size_t i = 0; i < names.size(); ++i) {
    if (row.rectified && static_cast<int>(i) < r.num_barriers && r.barriers[i].active) {
      out << (first ? "" : "|") << names[i];
      first = false;
    }
  }
  for (std::size_t i = 0; i < names.size(); ++i) {
    out << ',';
    put(out, i < row.h.size() ? row.h[i] : nan);
  }
  for (std::size_t i = 0; i < names.size(); ++i) {
    out << ','
        << (row.rectified && static_cast<int>(i) < r.num_barriers && r.barriers[i].active ? 1 : 0);
  }
  if (truth) {
    for (int i = 0; i < 3; ++i) {
      out << ',';
      put(out, row.has_truth ? row.truth_position_m[i] : nan);
    }
  }
  out << ',';
  if (row.matches >= 0) out << row.matches;
  out << '\n';
}

namespace {

void emitExpertise(YAML::Emitter& y, const Expertise& e) {
  y << YAML::BeginMap;
  y << YAML::Key << "roll_rad2" << YAML::Value << e.roll_rad2;
  y << YAML::Key << "pitch_rad2" << YAML::Value << e.pitch_rad2;
  y << YAML::Key << "thrust_n2" << YAML::Value << e.thrust_n2;
  y << YAML::Key << "total_acceleration_m2ps4" << YAML::Value << e.acceleration_m2ps4;
  y << YAML::Key << "duration_s" << YAML::Value << e.duration_s;
  y << YAML::EndMap;
}

void emitConstraints(YAML::Emitter& y, const std::vector<ConstraintReport>& reports) {
  y << YAML::BeginMap;
  for (const ConstraintReport& r : reports) {
    y << YAML::Key << r.name << YAML::Value << YAML::BeginMap;
    y << YAML::Key << "engaged" << YAML::Value << r.engaged;
    y << YAML::Key << "min_h" << YAML::Value;
    if (r.engaged) {
      y << r.min_h;
    } else {
      y << YAML::Null;
    }
    y << YAML::Key << "min_h_t_s" << YAML::Value << r.min_h_t_s;
    y << YAML::Key << "time_in_violation_s" << YAML::Value << r.time_in_violation_s;
    y << YAML::EndMap;
  }
  y << YAML::EndMap;
}

}  // namespace

std::string replayReportYaml(const ReplayReport& report, const ReplayOptions& options) {
  const ReplaySummary& s = report.summary;
  const ReplayComparison& c = report.comparison;
  YAML::Emitter y;
  y.SetDoublePrecision(17);
  y << YAML::BeginMap;
  y << YAML::Key << "bag" << YAML::Value << options.bag_path;
  y << YAML::Key << "label" << YAML::Value << options.label;
  y << YAML::Key << "scenario" << YAML::Value << report.scenario;
  y << YAML::Key << "config_source" << YAML::Value << report.config_source;
  y << YAML::Key << "state_source" << YAML::Value << report.state_source;
  y << YAML::Key << "summary" << YAML::Value << YAML::BeginMap;
  y << YAML::Key << "duration_s" << YAML::Value << s.duration_s;
  y << YAML::Key << "armed_s" << YAML::Value << s.armed_s;
  y << YAML::Key << "ticks" << YAML::Value << s.ticks;
  y << YAML::Key << "armed_ticks" << YAML::Value << s.armed_ticks;
  y << YAML::Key << "flights" << YAML::Value << s.flights;
  y << YAML::Key << "rectified_ticks" << YAML::Value << s.rectified_ticks;
  y << YAML::Key << "overridden_ticks" << YAML::Value << s.overridden_ticks;
  y << YAML::Key << "fraction_overridden" << YAML::Value << s.overriddenFraction();
  y << YAML::Key << "qp_relaxed_ticks" << YAML::Value << s.relaxed_ticks;
  y << YAML::Key << "rectifier_failed_ticks" << YAML::Value << s.failed_ticks;
  y << YAML::Key << "deepest_violation" << YAML::Value << s.deepest_violation;
  y << YAML::Key << "deepest_constraint" << YAML::Value << s.deepest_constraint;
  y << YAML::Key << "constraints" << YAML::Value;
  emitConstraints(y, s.constraints);
  y << YAML::Key << "expertise" << YAML::Value;
  emitExpertise(y, s.expertise);
  if (s.has_truth) {
    y << YAML::Key << "truth" << YAML::Value << YAML::BeginMap;
    y << YAML::Key << "deepest_violation_m" << YAML::Value << s.truth_deepest_violation_m;
    y << YAML::Key << "constraints" << YAML::Value;
    emitConstraints(y, s.truth_constraints);
    y << YAML::EndMap;
  }
  y << YAML::EndMap;
  y << YAML::Key << "comparison" << YAML::Value << YAML::BeginMap;
  y << YAML::Key << "result" << YAML::Value
    << (!c.has_recording ? "not_compared"
        : c.matched()    ? "matched"
                         : "mismatched");
  y << YAML::Key << "message" << YAML::Value << c.message;
  y << YAML::Key << "ticks_compared" << YAML::Value << c.ticks_compared;
  y << YAML::Key << "ticks_mismatched" << YAML::Value << c.ticks_mismatched;
  y << YAML::Key << "skipped_ticks" << YAML::Value << report.skipped_ticks;
  y << YAML::Key << "cmd_vel_checked" << YAML::Value << c.cmd_vel_checked;
  y << YAML::Key << "cmd_vel_matched" << YAML::Value << c.cmd_vel_matched;
  if (c.has_mismatch) {
    y << YAML::Key << "first_mismatch" << YAML::Value << YAML::BeginMap;
    y << YAML::Key << "index" << YAML::Value << c.first.index;
    y << YAML::Key << "tick" << YAML::Value << c.first.tick;
    y << YAML::Key << "stamp_s" << YAML::Value << c.first.stamp_s;
    y << YAML::Key << "t_s" << YAML::Value << c.first.t_s;
    y << YAML::Key << "field" << YAML::Value << c.first.field;
    y << YAML::Key << "recorded" << YAML::Value << c.first.recorded;
    y << YAML::Key << "replayed" << YAML::Value << c.first.replayed;
    y << YAML::EndMap;
  }
  if (c.has_recorded_expertise) {
    y << YAML::Key << "recorded_expertise_last_armed" << YAML::Value;
    emitExpertise(y, c.recorded_expertise);
  }
  y << YAML::EndMap;
  if (!report.config_differences.empty()) {
    y << YAML::Key << "config_differences" << YAML::Value << report.config_differences;
  }
  if (!report.notes.empty()) y << YAML::Key << "notes" << YAML::Value << report.notes;
  y << YAML::Key << "performance" << YAML::Value << YAML::BeginMap;
  y << YAML::Key << "messages_read" << YAML::Value << report.messages_read;
  y << YAML::Key << "read_s" << YAML::Value << report.read_s;
  y << YAML::Key << "replay_s" << YAML::Value << report.replay_s;
  y << YAML::Key << "ticks_per_s" << YAML::Value
    << (report.replay_s > 0.0 ? s.ticks / report.replay_s : 0.0);
  y << YAML::EndMap;
  y << YAML::EndMap;
  return std::string(y.c_str()) + "\n";
}

std::string formatReplayReport(const ReplayReport& report) {
  const ReplaySummary& s = report.summary;
  const ReplayComparison& c = report.comparison;
  std::ostringstream out;
  char line[512];
  std::snprintf(line, sizeof(line),
                "scenario %s, config from %s, state from %s\n"
                "%ld ticks over %.2f s, %.2f s armed in %ld flight(s); overridden %.1f %% of "
                "rectified ticks, QP relaxed on %ld, rectifier failed on %ld\n",
                report.scenario.c_str(), report.config_source.c_str(), report.state_source.c_str(),
                s.ticks, s.duration_s, s.armed_s, s.flights, 100.0 * s.overriddenFraction(),
                s.relaxed_ticks, s.failed_ticks);
  out << line;
  for (const ConstraintReport& r : s.constraints) {
    if (r.engaged) {
      std::snprintf(line, sizeof(line), "  %-20s min h %+9.4f at t = %7.2f s, %.2f s violated\n",
                    r.name.c_str(), r.min_h, r.min_h_t_s, r.time_in_violation_s);
    } else {
      std::snprintf(line, sizeof(line), "  %-20s never satisfied while armed\n", r.name.c_str());
    }
    out << line;
  }
  std::snprintf(line, sizeof(line),
                "expertise (eq. 21): roll %.4g rad^2, pitch %.4g rad^2, thrust %.4g N^2, "
                "total %.4g (m/s^2)^2 over %.2f s\n",
                s.expertise.roll_rad2, s.expertise.pitch_rad2, s.expertise.thrust_n2,
                s.expertise.acceleration_m2ps4, s.expertise.duration_s);
  out << line;
  if (s.has_truth) {
    std::snprintf(line, sizeof(line), "ground truth: deepest violation %.4f m\n",
                  s.truth_deepest_violation_m);
    out << line;
  }
  for (const std::string& n : report.notes) out << "note: " << n << "\n";
  for (const std::string& d : report.config_differences) out << "config differs: " << d << "\n";
  if (!c.has_recording) {
    out << c.message << "\n";
  } else if (c.has_mismatch && c.first.field == "cmd_vel") {
    std::snprintf(line, sizeof(line),
                  "MISMATCH: every tick matches its status, but %ld of %ld recorded cmd_vel "
                  "messages match no replayed command nearby; first near tick %u (stamp %.9f): "
                  "recorded %s, replayed %s\n",
                  c.cmd_vel_checked - c.cmd_vel_matched, c.cmd_vel_checked, c.first.tick,
                  c.first.stamp_s, c.first.recorded.c_str(), c.first.replayed.c_str());
    out << line;
  } else if (c.has_mismatch) {
    std::snprintf(line, sizeof(line),
                  "MISMATCH: %ld of %ld ticks differ; first at tick %u (row %ld, stamp %.9f, "
                  "t = %.3f s): %s recorded %s, replayed %s\n",
                  c.ticks_mismatched, c.ticks_compared, c.first.tick, c.first.index,
                  c.first.stamp_s, c.first.t_s, c.first.field.c_str(), c.first.recorded.c_str(),
                  c.first.replayed.c_str());
    out << line;
  } else if (c.ticks_compared > 0) {
    std::snprintf(line, sizeof(line),
                  "reproduced bit for bit: %ld ticks (and %ld of %ld cmd_vel messages)\n",
                  c.ticks_compared, c.cmd_vel_matched, c.cmd_vel_checked);
    out << line;
  } else {
    out << c.message << "\n";
  }
  return out.str();
}

// ---------------------------------------------------------------------------------------------
// AtomicFileWriter
// ---------------------------------------------------------------------------------------------

AtomicFileWriter::AtomicFileWriter(std::string path) : path_(std::move(path)) {
  temp_path_ = path_ + ".tmp." + std::to_string(::getpid());
}

AtomicFileWriter::~AtomicFileWriter() {
  if (!committed_ && file_) {
    file_->close();
    std::remove(temp_path_.c_str());
  }
}

bool AtomicFileWriter::open() {
  file_ = std::make_unique<std::ofstream>(temp_path_, std::ios::out | std::ios::trunc);
  if (!*file_) {
    error_ = path_ + ": cannot be written (" + std::strerror(errno) + ")";
    file_.reset();
    return false;
  }
  return true;
}

std::ostream& AtomicFileWriter::stream() { return *file_; }

bool AtomicFileWriter::commit() {
  if (!file_) return false;
  file_->flush();
  const bool ok = static_cast<bool>(*file_);
  file_->close();
  if (!ok || file_->fail()) {
    error_ = path_ + ": write failed";
    std::remove(temp_path_.c_str());
    file_.reset();
    return false;
  }
  if (std::rename(temp_path_.c_str(), path_.c_str()) != 0) {
    error_ = path_ + ": cannot be written (" + std::strerror(errno) + ")";
    std::remove(temp_path_.c_str());
    file_.reset();
    return false;
  }
  committed_ = true;
  file_.reset();
  return true;
}

}  // namespace wrapper
}  // namespace cbf_teleop
