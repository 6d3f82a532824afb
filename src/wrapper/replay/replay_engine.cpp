// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
#include "cbf_teleop/wrapper/replay/replay_engine.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "cbf_teleop/core/barrier.h"
#include "cbf_teleop/core/joystick_map.h"
#include "cbf_teleop/core/supervised_rectifier.h"
#include "cbf_teleop/core/thrust_map.h"
#include "cbf_teleop/wrapper/flight/conversions.h"

namespace cbf_teleop {
namespace wrapper {
namespace {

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

/// h of every barrier at a state (NaN without one), see ReplayRow::h.
void barrierValues(const std::vector<NamedBarrier>& barriers, bool have_state,
                   const VehicleState& state, std::vector<double>* h) {
  h->resize(barriers.size());
  for (std::size_t i = 0; i < barriers.size(); ++i) {
    (*h)[i] = have_state ? barrierValueAt(barriers[i].barrier, state)
                         : std::numeric_limits<double>::quiet_NaN();
  }
}

/// An input missing from a tick recorded less than this before the last message of the input's
/// topic in the bag (or after it) is taken as cut off by the end of the recording, not lost in
/// it: rosbag stops its topics at slightly different moments, and its connections lag one
/// another by less than this [s].
constexpr double kRecordingEndWindow_s = 0.5;
/// Without ~status, ticks are synthesised only this long after the last pose or joy message
/// [s]: longer than any of the node's timeouts and its pose-lost landing take.
constexpr double kSilenceSynthesised_s = 60.0;

/// Whether a tick whose status was recorded at `status_time` is near or past the end of the
/// recording of topic `v` (which has messages).
template <typename Sample>
bool pastRecordingEnd(const std::vector<Sample>& v, const ros::Time& status_time) {
  return !v.empty() && v.back().bag_time.toSec() <= status_time.toSec() + kRecordingEndWindow_s;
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

  /// RectifierNode::fusePendingPoses() for one pose, before the step at `step_time`.
  void fusePose(const PoseSample& p, const ros::Time& step_time) {
    core_.addPose(p.stamp.toSec(), p.position_m, p.orientation, step_time.toSec());
  }

  /// RectifierNode::joyCallback() with the receive time the node recorded.
  void receiveJoy(const JoySample& j, const ros::Time& received) {
    core_.receiveJoystick(mapJoystick(config_.joystick, j.axes, j.buttons), received.toSec());
  }

  /// For a sync tick: the receive time the node had for its last valid message.
  void setJoyReceiveTime(const ros::Time& received) {
    core_.setJoystickReceiveTime(received.toSec());
  }

  /// RectifierNode::step() at `now`; with `recorded`, the estimate is the recorded one (the node
  /// computed it with the same predict() call it fed the rectifier, so the doubles are the
  /// rectifier's input).
  void step(const ros::Time& now, const GivenEstimate* recorded, const LinkObservation& link,
            const InputSources& sources, ReplayRow* row) {
    core_.setLink(link);
    core_.setSources(sources);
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
    row->step = &step;
    barrierValues(config_.rectifier.barriers, step.estimator_initialized, step.state, &row->h);
  }

 private:
  const NodeConfig& config_;
  SupervisedRectifier core_;
};

/// Where a session's replay is in the recorded inputs.
struct SessionInputs {
  long pose_cursor = -1;  ///< Index of the last pose fused.
  long joy_cursor = -1;   ///< Index of the last joy message taken.
  std::uint32_t poses_mirrored = 0;
  std::uint32_t joys_mirrored = 0;
  std::uint32_t last_joy_seq = 0;  ///< joy_seq of the previous status.
};

/// One run of the node between restarts (the tick counter going back): a fresh mirror, and how
/// far the replay has followed it.
struct Session {
  explicit Session(const NodeConfig& c) : config(c), mirror(c) {}
  const NodeConfig& config;
  NodeMirror mirror;
  SessionInputs in;
  bool use_estimator = true;  ///< The state from the re-run estimator (else the recorded one).
  bool synced = false;        ///< The mirror's state is the node's (see BagReplay).
  std::uint32_t previous_tick = 0;
  long skipped = 0;  ///< Ticks skipped in a row before the next sync, with the first's reason.
  std::uint32_t skipped_from = 0;
  std::string skip_reason;
};

/// A tick's joystick messages in the bag: the joy_received_this_tick the node got since the
/// previous tick, the newest with header.seq joy_seq.
struct JoyWindow {
  long count = 0;  ///< joy_received_this_tick.
  long first = 0;  ///< Index of the oldest of them the bag has.
  long last = -1;  ///< Index of the newest; −1 when the bag lacks it.
  bool ok = true;  ///< The newest is in the bag and the node's counters agree.
};

/// replayRecordedTicks(): the sessions of a bag, each tick through the phases below in turn.
class RecordedReplay {
 public:
  RecordedReplay(const ReplayOptions& options, const RecordedBag& bag, const ReplayConfigs& configs,
                 ReplayReport* report)
      : options_(options),
        bag_(bag),
        configs_(configs),
        report_(*report),
        cmp_(report->comparison),
        notes_(report->notes),
        analyzer_(
            barrierNames(configs.first().rectifier.barriers),
            bag.truth.empty() ? std::vector<NamedBarrier>() : configs.first().rectifier.barriers) {}

  void run(const ReplayRowCallback& on_row);

 private:
  static std::vector<std::string> barrierNames(const std::vector<NamedBarrier>& barriers) {
    std::vector<std::string> names;
    for (const NamedBarrier& b : barriers) names.push_back(b.name);
    return names;
  }

  // The phases of a session and of each of its ticks.
  /// One past the session's last status (the tick counter goes back after it).
  std::size_t sessionEnd(std::size_t k) const;
  /// Whether the estimator can be re-run on this session (options.state_source; with kAuto:
  /// the bag has every pose the node fused up to the first tick that fused any).
  bool estimatorReplayable(std::size_t k, std::size_t end);
  void replaySession(std::size_t k, std::size_t end, const ReplayRowCallback& on_row);
  /// Ticks missing from the bag before `s`: a mismatch unless the node was disarmed, and
  /// the session must be synchronised again.
  void checkTickGap(const StatusSample& s, Session* session);
  /// The poses the node fused for tick i; false when the recording of poses ended before them
  /// (the replay stops). Falls back to the recorded estimate when they are missing (kAuto).
  bool fuseTickPoses(std::size_t i, Session* session);
  JoyWindow locateTickJoys(const StatusSample& s, const Session& session);
  /// Before the session is in sync: whether tick `s` can start it (a fresh supervisor with the
  /// node's last joystick reading); false skips the tick.
  bool synchronise(const StatusSample& s, JoyWindow* joys, Session* session);
  /// In sync: whether the tick can be stepped with the joystick messages the bag has; false
  /// (disarmed, messages missing) skips it until the next sync.
  bool joysInSync(const StatusSample& s, const JoyWindow& joys, Session* session);
  void feedTickJoys(const StatusSample& s, const JoyWindow& joys, Session* session);
  void stepAndCompare(std::size_t i, Session* session, const ReplayRowCallback& on_row);
  void compareTick(const StatusSample& s, bool estimate);
  /// Notes on what the node dropped, the state source, the cmd_vel check, the summary.
  void finish();

  bool fusePoses(const StatusSample& s, NodeMirror* mirror, SessionInputs* in,
                 std::string* problem);
  /// Each recorded cmd_vel against the replayed Twists within cmd_match_window_s.
  void checkCmdVel();
  void mismatch(const std::string& field, const std::string& recorded, const std::string& replayed,
                std::uint32_t tick, double stamp_s);
  void skip(const StatusSample& s, const std::string& reason, Session* session);
  void flushSkipped(Session* session);
  /// The recording of `topic` ended before an input of tick i: it and the later ones are not
  /// replayed.
  void endOfRecording(std::size_t i, const std::string& topic);

  const ReplayOptions& options_;
  const RecordedBag& bag_;
  const ReplayConfigs& configs_;
  ReplayReport& report_;
  ReplayComparison& cmp_;
  std::vector<std::string>& notes_;
  FlightAnalyzer analyzer_;

  std::vector<std::pair<ros::Time, geometry_msgs::Twist>> replayed_cmds_;
  std::vector<ReplayMismatch> replayed_where_;  ///< Row identity of each replayed_cmds_ entry.
  long index_ = 0;                              ///< Rows so far.
  double first_stamp_ = std::numeric_limits<double>::quiet_NaN();
  std::size_t truth_i_ = 0;
  std::vector<std::string> sources_;  ///< State source per session.
  bool tick_mismatch_ = false;        ///< The current tick differs.
  bool recording_ended_ = false;
  ReplayRow row_;

  long dropped_by_node_poses_ = 0;
  long dropped_by_node_joys_ = 0;
  long recorder_lost_joys_ = 0;  ///< Older joy messages of a tick the bag lacks.
};

void RecordedReplay::run(const ReplayRowCallback& on_row) {
  cmp_.has_recording = true;
  long session = 0;
  for (std::size_t k = 0; k < bag_.statuses.size() && !recording_ended_;) {
    const std::size_t end = sessionEnd(k);
    if (session++ > 0) {
      notes_.push_back("the node restarted (tick counter back to " +
                       std::to_string(bag_.statuses[k].tick) + ") at stamp " +
                       num(bag_.statuses[k].stamp.toSec()) + ": a new session from fresh objects");
    }
    replaySession(k, end, on_row);
    k = end;
  }
  finish();
}

std::size_t RecordedReplay::sessionEnd(std::size_t k) const {
  std::size_t end = k + 1;
  while (end < bag_.statuses.size() &&
         tickContinues(bag_.statuses[end - 1].tick, bag_.statuses[end].tick)) {
    ++end;
  }
  return end;
}

bool RecordedReplay::estimatorReplayable(std::size_t k, std::size_t end) {
  if (options_.state_source != ReplayOptions::StateSource::kAuto) {
    return options_.state_source == ReplayOptions::StateSource::kEstimator;
  }
  std::size_t f = k;
  while (f < end && bag_.statuses[f].poses_fused == 0) ++f;
  if (f == end) return true;
  const StatusSample& sf = bag_.statuses[f];
  const long last = locateSeq(bag_.poses, sf.pose_seq, 0, sf.bag_time);
  const long first = last - static_cast<long>(sf.poses_fused) + 1;
  if (last >= 0 && first >= 0 && seqContiguous(bag_.poses, first, last)) return true;
  notes_.push_back("the bag lacks poses the node fused by tick " + std::to_string(sf.tick) +
                   " (the recorder started after the mocap): the rectifier is replayed on the "
                   "estimate the node recorded, and the estimator's parameters are not checked");
  return false;
}

void RecordedReplay::replaySession(std::size_t k, std::size_t end,
                                   const ReplayRowCallback& on_row) {
  Session session(configs_.at(bag_.statuses[k].bag_time));
  session.use_estimator = estimatorReplayable(k, end);
  for (std::size_t i = k; i < end; ++i) {
    const StatusSample& s = bag_.statuses[i];
    tick_mismatch_ = false;
    checkTickGap(s, &session);
    if (!fuseTickPoses(i, &session)) break;
    JoyWindow joys = locateTickJoys(s, session);
    if (joys.count > 0 && joys.last < 0 && pastRecordingEnd(bag_.joys, s.bag_time)) {
      endOfRecording(i, options_.joy_topic);
      break;
    }
    const bool steps =
        session.synced ? joysInSync(s, joys, &session) : synchronise(s, &joys, &session);
    if (!steps) continue;
    feedTickJoys(s, joys, &session);
    stepAndCompare(i, &session, on_row);
  }
  flushSkipped(&session);
  sources_.push_back(session.use_estimator ? "estimator" : "recorded");
}

void RecordedReplay::checkTickGap(const StatusSample& s, Session* session) {
  if (session->synced && s.tick != session->previous_tick + 1) {
    if (static_cast<FlightMode>(s.mode) != FlightMode::kDisarmed) {
      mismatch(
          "ticks", "tick " + std::to_string(s.tick),
          "tick " + std::to_string(session->previous_tick + 1) + " (ticks missing from the bag)",
          s.tick, s.stamp.toSec());
      ++cmp_.ticks_mismatched;
    }
    notes_.push_back("ticks " + std::to_string(session->previous_tick + 1) + ".." +
                     std::to_string(s.tick - 1) + " are not in the bag");
    session->synced = false;
  }
  session->previous_tick = s.tick;
}

bool RecordedReplay::fuseTickPoses(std::size_t i, Session* session) {
  // By the node's count, whether synchronised or not (the estimator needs them all).
  if (!session->use_estimator) return true;
  const StatusSample& s = bag_.statuses[i];
  std::string problem;
  if (fusePoses(s, &session->mirror, &session->in, &problem)) return true;
  if (options_.state_source != ReplayOptions::StateSource::kEstimator) {
    session->use_estimator = false;
    notes_.push_back(problem +
                     ": from there on the rectifier is replayed on the estimate the node "
                     "recorded");
    return true;
  }
  if (pastRecordingEnd(bag_.poses, s.bag_time)) {
    endOfRecording(i, options_.pose_topic);
    return false;
  }
  mismatch("inputs.pose", problem, "--state-source estimator", s.tick, s.stamp.toSec());
  return true;
}

JoyWindow RecordedReplay::locateTickJoys(const StatusSample& s, const Session& session) {
  // A publisher with a queue of 1 drops messages per subscriber under load, so the node and
  // the recorder may each miss some; the command depends on the newest (the latest reading)
  // and on the buttons OR-ed over the others.
  const SessionInputs& in = session.in;
  JoyWindow w;
  w.count = s.joy_received_this_tick;
  w.first = in.joy_cursor + 1;
  w.last = in.joy_cursor;
  if (w.count > 0) {
    w.last = locateSeq(bag_.joys, s.joy_seq, session.synced ? in.joy_cursor + 1 : 0, s.bag_time);
    w.ok = w.last >= 0;
    if (w.ok) {
      w.first = w.last;
      long count = 1;
      const bool bounded = session.synced && in.joys_mirrored > 0;
      while (count < w.count && w.first - 1 > (session.synced ? in.joy_cursor : -1) &&
             seqAfter(bag_.joys[w.first - 1].seq, bag_.joys[w.first].seq) &&
             (!bounded || seqAfter(in.last_joy_seq, bag_.joys[w.first - 1].seq))) {
        --w.first;
        ++count;
      }
      recorder_lost_joys_ += w.count - count;
    }
  }
  if (session.synced && s.joy_received - in.joys_mirrored != s.joy_received_this_tick) {
    w.ok = false;
  }
  return w;
}

bool RecordedReplay::synchronise(const StatusSample& s, JoyWindow* joys, Session* session) {
  const FlightMode recorded_mode = static_cast<FlightMode>(s.mode);
  if (s.tick != 0 && recorded_mode != FlightMode::kDisarmed) {
    skip(s,
         std::string("the node was ") + toString(recorded_mode) +
             " and its state cannot be rebuilt before it is seen disarmed",
         session);
    return false;
  }
  if (!joys->ok) {
    skip(s, "joystick messages the node received then are not in the bag", session);
    return false;
  }
  // A DISARMED tick of a running node: a fresh supervisor given the node's latest valid
  // joystick reading from before this tick (for the arm button's edge).
  const JoystickMapping& mapping = session->config.joystick;
  long preroll = -1;
  // Counted modulo 2^32, as the node's counter wraps.
  const std::uint32_t earlier = s.joy_received - static_cast<std::uint32_t>(joys->count);
  if (s.tick != 0 && earlier > 0) {
    long j = joys->count > 0 ? joys->first - 1 : locateSeq(bag_.joys, s.joy_seq, 0, s.bag_time);
    for (std::uint32_t n = 0; j >= 0 && n < earlier; --j, ++n) {
      if (mapJoystick(mapping, bag_.joys[j].axes, bag_.joys[j].buttons).valid) {
        preroll = j;
        break;
      }
    }
    if (preroll < 0) {
      skip(s, "the joystick messages the node had before are not in the bag", session);
      return false;
    }
  }
  flushSkipped(session);
  if (s.tick != 0) {
    session->mirror.resetSupervisor();
    if (preroll >= 0) {
      const JoySample& p = bag_.joys[preroll];
      session->mirror.preRoll(s.stamp, mapJoystick(mapping, p.axes, p.buttons),
                              s.joy_receive_stamp);
    }
    session->mirror.setJoyReceiveTime(s.joy_receive_stamp);
  }
  if (joys->count == 0 && s.joy_received > 0) {
    const long at = locateSeq(bag_.joys, s.joy_seq, 0, s.bag_time);
    if (at >= 0) joys->last = at;
  }
  session->in.joy_cursor = joys->first - 1;
  session->synced = true;
  return true;
}

bool RecordedReplay::joysInSync(const StatusSample& s, const JoyWindow& joys, Session* session) {
  if (joys.ok) return true;
  if (static_cast<FlightMode>(s.mode) == FlightMode::kDisarmed) {
    // Nothing flies on it; rebuild the state at the next disarmed tick that can be.
    session->synced = false;
    skip(s, "joystick messages the node received then are not in the bag", session);
    if (joys.last >= 0) session->in.joy_cursor = std::max(session->in.joy_cursor, joys.last);
    return false;
  }
  mismatch("inputs.joy",
           std::to_string(joys.count) + " joy message(s) up to seq " + std::to_string(s.joy_seq),
           "its newest is not in the bag", s.tick, s.stamp.toSec());
  return true;
}

void RecordedReplay::feedTickJoys(const StatusSample& s, const JoyWindow& joys, Session* session) {
  SessionInputs& in = session->in;
  if (joys.count > 0 && joys.last >= 0) {
    if (in.joys_mirrored > 0 && joys.first > in.joy_cursor + 1) {
      dropped_by_node_joys_ += joys.first - in.joy_cursor - 1;
    }
    for (long j = std::max(joys.first, in.joy_cursor + 1); j <= joys.last; ++j) {
      session->mirror.receiveJoy(bag_.joys[j], s.joy_receive_stamp);
    }
  }
  if (joys.last >= 0) in.joy_cursor = std::max(in.joy_cursor, joys.last);
  in.joys_mirrored = s.joy_received;
  in.last_joy_seq = s.joy_seq;
}

void RecordedReplay::stepAndCompare(std::size_t i, Session* session,
                                    const ReplayRowCallback& on_row) {
  const StatusSample& s = bag_.statuses[i];
  const GivenEstimate recorded{s.estimator_initialized, s.pose_age_s, s.state, s.coast_recorded};
  session->mirror.step(s.stamp, session->use_estimator ? nullptr : &recorded, s.link, s.sources,
                       &row_);
  if (!std::isfinite(first_stamp_)) first_stamp_ = row_.stamp_s;
  row_.index = index_;
  row_.tick = s.tick;
  row_.t_s = row_.stamp_s - first_stamp_;
  while (truth_i_ + 1 < bag_.truth.size() && bag_.truth[truth_i_ + 1].stamp_s <= row_.stamp_s) {
    ++truth_i_;
  }
  row_.has_truth = !bag_.truth.empty() && bag_.truth[truth_i_].stamp_s <= row_.stamp_s;
  if (row_.has_truth) row_.truth_position_m = bag_.truth[truth_i_].position_m;

  compareTick(s, session->use_estimator);
  ++cmp_.ticks_compared;
  if (tick_mismatch_) ++cmp_.ticks_mismatched;
  row_.matches = tick_mismatch_ ? 0 : 1;
  if (static_cast<FlightMode>(s.mode) == FlightMode::kArmed) {
    cmp_.has_recorded_expertise = true;
    cmp_.recorded_expertise = s.expertise;
  }

  replayed_cmds_.emplace_back(s.bag_time, toTwist(row_.command, session->config.trim));
  ReplayMismatch where;
  where.index = index_;
  where.tick = s.tick;
  where.stamp_s = s.stamp.toSec();
  where.t_s = row_.t_s;
  replayed_where_.push_back(where);
  analyzer_.add(row_);
  if (on_row) on_row(row_);
  ++index_;
  if ((i & 255) == 0) {
    options_.reportProgress(0.5 + 0.5 * static_cast<double>(i) / bag_.statuses.size());
  }
}

void RecordedReplay::compareTick(const StatusSample& s, bool estimate) {
  // The estimate (when re-run), the mode, the command; bit for bit.
  const std::uint32_t tick = s.tick;
  const double stamp = s.stamp.toSec();
  if (estimate) {
    if (row_.estimator_initialized != s.estimator_initialized) {
      mismatch("state.initialized", s.estimator_initialized ? "true" : "false",
               row_.estimator_initialized ? "true" : "false", tick, stamp);
    }
    const double rec[11] = {
        s.state.position_m.x(),   s.state.position_m.y(),   s.state.position_m.z(),
        s.state.velocity_mps.x(), s.state.velocity_mps.y(), s.state.velocity_mps.z(),
        s.state.yaw_rad,          s.state.tilt_rad,         s.state.roll_rad,
        s.state.pitch_rad,        s.state.attitude_age_s};
    const double rep[11] = {
        row_.state.position_m.x(),   row_.state.position_m.y(),   row_.state.position_m.z(),
        row_.state.velocity_mps.x(), row_.state.velocity_mps.y(), row_.state.velocity_mps.z(),
        row_.state.yaw_rad,          row_.state.tilt_rad,         row_.state.roll_rad,
        row_.state.pitch_rad,        row_.state.attitude_age_s};
    static const char* const kStateFields[11] = {
        "state.position_m.x",   "state.position_m.y",   "state.position_m.z",
        "state.velocity_mps.x", "state.velocity_mps.y", "state.velocity_mps.z",
        "state.yaw_rad",        "state.tilt_rad",       "state.roll_rad",
        "state.pitch_rad",      "state.attitude_age_s"};
    const int fields = s.attitude_recorded ? 11 : 8;
    for (int f = 0; f < fields; ++f) {
      if (!sameBits(rec[f], rep[f]))
        mismatch(kStateFields[f], num(rec[f]), num(rep[f]), tick, stamp);
    }
  }
  if (static_cast<std::uint8_t>(row_.mode) != s.mode) {
    mismatch("mode", modeName(s.mode), toString(row_.mode), tick, stamp);
  }
  const double crec[4] = {s.command.roll_rad, s.command.pitch_rad, s.command.yaw_rate_radps,
                          s.command.thrust_pwm};
  const double crep[4] = {row_.command.roll_rad, row_.command.pitch_rad,
                          row_.command.yaw_rate_radps, row_.command.thrust_pwm};
  static const char* const kCommandFields[4] = {"command.roll_rad", "command.pitch_rad",
                                                "command.yaw_rate_radps", "command.thrust_pwm"};
  for (int f = 0; f < 4; ++f) {
    if (!sameBits(crec[f], crep[f]))
      mismatch(kCommandFields[f], num(crec[f]), num(crep[f]), tick, stamp);
  }
}

void RecordedReplay::finish() {
  if (recorder_lost_joys_ > 0) {
    notes_.push_back("the bag lacks " + std::to_string(recorder_lost_joys_) +
                     " joy message(s) the node received together with a newer one (dropped by "
                     "the publisher's queue towards the recorder); the node OR-ed their buttons, "
                     "the replay ORs those it has");
  }
  if (dropped_by_node_poses_ > 0 || dropped_by_node_joys_ > 0) {
    notes_.push_back("the node's subscriber queues dropped " +
                     std::to_string(dropped_by_node_poses_) + " pose and " +
                     std::to_string(dropped_by_node_joys_) +
                     " joy message(s) that are in the bag (it was stalled, or the publisher's "
                     "queue dropped them); the replay skips the same");
  }
  report_.state_source = sources_.empty() ? "none" : sources_.front();
  for (const std::string& s : sources_) {
    if (s != report_.state_source) report_.state_source = "mixed (per session)";
  }
  checkCmdVel();
  if (cmp_.ticks_compared == 0) {
    cmp_.message = "no recorded tick could be replayed";
  } else {
    cmp_.message = cmp_.has_mismatch ? "mismatch" : "reproduced bit for bit";
  }
  report_.summary = analyzer_.summary();
}

void RecordedReplay::mismatch(const std::string& field, const std::string& recorded,
                              const std::string& replayed, std::uint32_t tick, double stamp_s) {
  tick_mismatch_ = true;
  if (cmp_.has_mismatch) return;
  cmp_.has_mismatch = true;
  cmp_.first.index = index_;
  cmp_.first.tick = tick;
  cmp_.first.stamp_s = stamp_s;
  cmp_.first.t_s = std::isfinite(first_stamp_) ? stamp_s - first_stamp_ : 0.0;
  cmp_.first.field = field;
  cmp_.first.recorded = recorded;
  cmp_.first.replayed = replayed;
}

void RecordedReplay::skip(const StatusSample& s, const std::string& reason, Session* session) {
  if (session->skipped == 0) {
    session->skipped_from = s.tick;
    session->skip_reason = reason;
  }
  ++session->skipped;
}

void RecordedReplay::flushSkipped(Session* session) {
  if (session->skipped == 0) return;
  notes_.push_back(std::to_string(session->skipped) + " recorded tick(s) from tick " +
                   std::to_string(session->skipped_from) + " skipped: " + session->skip_reason);
  report_.skipped_ticks += session->skipped;
  session->skipped = 0;
}

void RecordedReplay::endOfRecording(std::size_t i, const std::string& topic) {
  recording_ended_ = true;
  cmp_.ticks_after_recording_end = static_cast<long>(bag_.statuses.size() - i);
  const double end_s = topic == options_.joy_topic ? bag_.joys.back().bag_time.toSec()
                                                   : bag_.poses.back().bag_time.toSec();
  notes_.push_back("the recording of " + topic + " ends (bag time " + num(end_s) +
                   ") before an input of tick " + std::to_string(bag_.statuses[i].tick) +
                   ": the last " + std::to_string(cmp_.ticks_after_recording_end) +
                   " recorded tick(s) cannot be checked (a recording stopped while the node "
                   "ran), and are not replayed");
}

bool RecordedReplay::fusePoses(const StatusSample& s, NodeMirror* mirror, SessionInputs* in,
                               std::string* problem) {
  if (seqAfter(s.poses_fused, in->poses_mirrored)) {
    *problem = "the node's pose counter went back at tick " + std::to_string(s.tick);
    in->poses_mirrored = s.poses_fused;
    return false;
  }
  const long n = static_cast<long>(s.poses_fused - in->poses_mirrored);
  if (n == 0) return true;
  const long last = locateSeq(bag_.poses, s.pose_seq, in->pose_cursor + 1, s.bag_time);
  const long first = last - n + 1;
  if (last < 0 || first < 0 || first <= in->pose_cursor ||
      !seqContiguous(bag_.poses, first, last)) {
    *problem = "the bag lacks pose(s) the node fused at tick " + std::to_string(s.tick) +
               " (up to seq " + std::to_string(s.pose_seq) + ")";
    in->poses_mirrored = s.poses_fused;
    if (last >= 0) in->pose_cursor = last;
    return false;
  }
  // More poses in the bag than the node fused: its subscriber queue dropped the oldest ones
  // while it was stalled, as roscpp does; skip the same.
  if (in->poses_mirrored > 0 && first > in->pose_cursor + 1) {
    dropped_by_node_poses_ += first - in->pose_cursor - 1;
  }
  for (long j = first; j <= last; ++j) mirror->fusePose(bag_.poses[j], s.stamp);
  in->pose_cursor = last;
  in->poses_mirrored = s.poses_fused;
  return true;
}

void RecordedReplay::checkCmdVel() {
  const std::vector<std::pair<ros::Time, geometry_msgs::Twist>>& replayed = replayed_cmds_;
  const std::vector<ReplayMismatch>& where = replayed_where_;
  ReplayComparison* cmp = &cmp_;
  if (replayed.empty() || bag_.cmds.empty()) return;
  const double w = options_.cmd_match_window_s;
  const double first = replayed.front().first.toSec();
  const double last = replayed.back().first.toSec();
  // cmd_vel of a tick is published just before its status; the two travel to the recorder on
  // connections of their own, which may reorder them by up to about two periods.
  const double reorder_s = 2.0 / configs_.first().rate_hz;
  const geometry_msgs::Twist zero;
  for (const CmdSample& c : bag_.cmds) {
    const double t = c.bag_time.toSec();
    // Commands of ticks before the first replayed one (skipped, or before the recording of
    // ~status began) cannot be checked.
    if (t < first - 1e-3) {
      ++cmp->cmd_vel_unchecked;
      continue;
    }
    // The node's zero thrust on its way out follows its last tick with no tick after it.
    if (sameTwist(c.twist, zero)) {
      const auto next =
          std::upper_bound(replayed.begin(), replayed.end(), t,
                           [](double v, const std::pair<ros::Time, geometry_msgs::Twist>& a) {
                             return v < a.first.toSec();
                           });
      if (next == replayed.end() || next->first.toSec() > t + reorder_s) {
        ++cmp->cmd_vel_exit_zeros;
        continue;
      }
    }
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
      ++cmp->cmd_vel_checked;
      ++cmp->cmd_vel_matched;
    } else if (t >= last - reorder_s && sameTwist(c.twist, zero)) {
      // The first exit zeros can reach the recorder before the last tick's status.
      ++cmp->cmd_vel_exit_zeros;
    } else if (t >= last - reorder_s) {
      // A command of a tick after the last replayed one (its status is not in the recording,
      // or the replay stopped where an input's recording ended): it cannot be checked.
      ++cmp->cmd_vel_unchecked;
    } else {
      ++cmp->cmd_vel_checked;
      if (!cmp->has_mismatch) {
        const auto i = nearest == replayed.end() ? replayed.size() - 1 : nearest - replayed.begin();
        cmp->has_mismatch = true;
        cmp->first = where[i];
        cmp->first.field = "cmd_vel";
        cmp->first.recorded = twistText(c.twist);
        cmp->first.replayed = twistText(replayed[i].second) + " (the nearest tick)";
      }
    }
  }
  if (cmp->cmd_vel_unchecked > 0) {
    notes_.push_back(std::to_string(cmp->cmd_vel_unchecked) +
                     " recorded cmd_vel message(s) before the first or after the last replayed "
                     "tick match no replayed command: commands of ticks whose status is not in "
                     "the recording (it started or stopped while the node ran), not checked");
  }
}

}  // namespace

void replayRecordedTicks(const ReplayOptions& options, const RecordedBag& bag,
                         const ReplayConfigs& configs, const ReplayRowCallback& on_row,
                         ReplayReport* report) {
  RecordedReplay(options, bag, configs, report).run(on_row);
}

void replaySynthesisedTicks(const ReplayOptions& options, const RecordedBag& bag,
                            const ReplayConfigs& configs, const ReplayRowCallback& on_row,
                            ReplayReport* report) {
  std::vector<std::string>& notes = report->notes;
  const NodeConfig& config = configs.first();
  report->state_source = "estimator, ticks synthesised at node.rate_hz";
  report->comparison.message = "no recorded commands to compare";
  if (!bag.cmds.empty()) {
    notes.push_back(
        "cmd_vel is in the bag, but without the node's ~status its messages cannot be matched "
        "to ticks");
  }
  notes.push_back("no " + options.status_topic +
                  " in the bag: ticks synthesised at node.rate_hz from the first message, each "
                  "using the inputs the recorder had received by then");
  double begin = std::numeric_limits<double>::infinity();
  double end = -begin;
  if (!bag.poses.empty()) {
    begin = std::min(begin, bag.poses.front().bag_time.toSec());
    end = std::max(end, bag.poses.back().bag_time.toSec());
  }
  if (!bag.joys.empty()) {
    begin = std::min(begin, bag.joys.front().bag_time.toSec());
    end = std::max(end, bag.joys.back().bag_time.toSec());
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
      bag.truth.empty() ? std::vector<NamedBarrier>() : config.rectifier.barriers);
  std::size_t pose_i = 0, joy_i = 0, truth_i = 0;
  ReplayRow row;
  double last_input_s = begin;
  long skipped_ticks = 0;
  for (long k = 0; k < num_ticks; ++k) {
    // Long after the last input the node has long landed and disarmed, and every tick repeats
    // the one before: ticks are synthesised again from just before the next input. (A corrupt
    // stamp far in the future would otherwise ask for billions of ticks.)
    const double next_input_s =
        std::min(pose_i < bag.poses.size() ? bag.poses[pose_i].bag_time.toSec() : end,
                 joy_i < bag.joys.size() ? bag.joys[joy_i].bag_time.toSec() : end);
    const double tick_s = begin + static_cast<double>(k) * period;
    if (tick_s - last_input_s > kSilenceSynthesised_s && next_input_s - tick_s > period) {
      const long resume = static_cast<long>(std::floor((next_input_s - begin) / period));
      if (resume > k) {
        skipped_ticks += resume - k;
        k = resume;
      }
    }
    const ros::Time now = t0 + ros::Duration(static_cast<double>(k) * period);
    while (pose_i < bag.poses.size() && bag.poses[pose_i].bag_time <= now) {
      last_input_s = std::max(last_input_s, bag.poses[pose_i].bag_time.toSec());
      mirror.fusePose(bag.poses[pose_i++], now);
    }
    while (joy_i < bag.joys.size() && bag.joys[joy_i].bag_time <= now) {
      last_input_s = std::max(last_input_s, bag.joys[joy_i].bag_time.toSec());
      mirror.receiveJoy(bag.joys[joy_i], bag.joys[joy_i].bag_time);
      ++joy_i;
    }
    // No status: the link and the sources are unknown.
    mirror.step(now, nullptr, LinkObservation{}, InputSources{}, &row);
    row.index = k;
    row.tick = static_cast<std::uint32_t>(k);
    row.t_s = now.toSec() - begin;
    while (truth_i + 1 < bag.truth.size() && bag.truth[truth_i + 1].stamp_s <= now.toSec())
      ++truth_i;
    row.has_truth = !bag.truth.empty() && bag.truth[truth_i].stamp_s <= now.toSec();
    if (row.has_truth) row.truth_position_m = bag.truth[truth_i].position_m;
    row.matches = -1;
    analyzer.add(row);
    if (on_row) on_row(row);
    if ((k & 255) == 0) options.reportProgress(0.5 + 0.5 * static_cast<double>(k) / num_ticks);
  }
  if (skipped_ticks > 0) {
    notes.push_back(std::to_string(skipped_ticks) + " ticks more than " +
                    std::to_string(static_cast<int>(kSilenceSynthesised_s)) +
                    " s after the last pose or joy message were not synthesised");
  }
  report->summary = analyzer.summary();
}

}  // namespace wrapper
}  // namespace cbf_teleop
