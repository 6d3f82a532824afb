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
            ReplayRow* row) {
    core_.setLink(link);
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

/// replayRecordedTicks() with its counters across sessions.
struct RecordedReplay {
  const ReplayOptions& options;
  const RecordedBag& bag;
  const ReplayConfigs& configs;
  std::vector<std::string>& notes;

  /// Where a session's replay is in the recorded inputs.
  struct SessionInputs {
    long pose_cursor = -1;  ///< Index of the last pose fused.
    long joy_cursor = -1;   ///< Index of the last joy message taken.
    std::uint32_t poses_mirrored = 0;
    std::uint32_t joys_mirrored = 0;
    std::uint32_t last_joy_seq = 0;  ///< joy_seq of the previous status.
  };
  long dropped_by_node_poses = 0;
  long dropped_by_node_joys = 0;
  long recorder_lost_joys = 0;  ///< Older joy messages of a tick the bag lacks.

  void run(const ReplayRowCallback& on_row, ReplayReport* report);
  /// The poses the node fused for status `s` into `mirror`; false (and why) when the bag lacks
  /// any of them.
  bool fusePoses(const StatusSample& s, NodeMirror* mirror, SessionInputs* in,
                 std::string* problem);
  /// Each recorded cmd_vel against the replayed Twists within cmd_match_window_s.
  void checkCmdVel(const std::vector<std::pair<ros::Time, geometry_msgs::Twist>>& replayed,
                   const std::vector<ReplayMismatch>& where, ReplayComparison* cmp) const;
};

bool RecordedReplay::fusePoses(const StatusSample& s, NodeMirror* mirror, SessionInputs* in,
                               std::string* problem) {
  if (s.poses_fused < in->poses_mirrored) {
    *problem = "the node's pose counter went back at tick " + std::to_string(s.tick);
    in->poses_mirrored = s.poses_fused;
    return false;
  }
  const long n = static_cast<long>(s.poses_fused - in->poses_mirrored);
  if (n == 0) return true;
  const long last = locateSeq(bag.poses, s.pose_seq, in->pose_cursor + 1, s.bag_time);
  const long first = last - n + 1;
  if (last < 0 || first < 0 || first <= in->pose_cursor || !seqContiguous(bag.poses, first, last)) {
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
  for (long j = first; j <= last; ++j) mirror->fusePose(bag.poses[j], s.stamp);
  in->pose_cursor = last;
  in->poses_mirrored = s.poses_fused;
  return true;
}

void RecordedReplay::run(const ReplayRowCallback& on_row, ReplayReport* report) {
  ReplayComparison& cmp = report->comparison;
  cmp.has_recording = true;
  const std::vector<NamedBarrier>& barriers0 = configs.first().rectifier.barriers;
  std::vector<std::string> names;
  for (const NamedBarrier& b : barriers0) names.push_back(b.name);
  FlightAnalyzer analyzer(names, bag.truth.empty() ? std::vector<NamedBarrier>() : barriers0);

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
  while (k < bag.statuses.size()) {
    std::size_t end = k + 1;
    while (end < bag.statuses.size() && bag.statuses[end].tick > bag.statuses[end - 1].tick) ++end;
    const NodeConfig& config = configs.at(bag.statuses[k].bag_time);
    if (session > 0) {
      notes.push_back("the node restarted (tick counter back to " +
                      std::to_string(bag.statuses[k].tick) + ") at stamp " +
                      num(bag.statuses[k].stamp.toSec()) + ": a new session from fresh objects");
    }
    ++session;
    NodeMirror mirror(config);
    SessionInputs in;

    // The estimator can be re-run if the bag has every pose the node fused up to the first
    // tick that fused any.
    bool use_estimator = options.state_source != ReplayOptions::StateSource::kRecorded;
    if (options.state_source == ReplayOptions::StateSource::kAuto) {
      std::size_t f = k;
      while (f < end && bag.statuses[f].poses_fused == 0) ++f;
      if (f < end) {
        const StatusSample& sf = bag.statuses[f];
        const long last = locateSeq(bag.poses, sf.pose_seq, 0, sf.bag_time);
        const long first = last - static_cast<long>(sf.poses_fused) + 1;
        use_estimator = last >= 0 && first >= 0 && seqContiguous(bag.poses, first, last);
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
      const StatusSample& s = bag.statuses[i];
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
        last = locateSeq(bag.joys, s.joy_seq, synced ? in.joy_cursor + 1 : 0, s.bag_time);
        joy_ok = last >= 0;
        if (joy_ok) {
          first = last;
          long count = 1;
          const bool bounded = synced && in.joys_mirrored > 0;
          while (count < m && first - 1 > (synced ? in.joy_cursor : -1) &&
                 bag.joys[first - 1].seq < bag.joys[first].seq &&
                 (!bounded || bag.joys[first - 1].seq > in.last_joy_seq)) {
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
          long j = m > 0 ? first - 1 : locateSeq(bag.joys, s.joy_seq, 0, s.bag_time);
          for (long n = 0; j >= 0 && n < earlier; --j, ++n) {
            const JoystickReading r =
                mapJoystick(config.joystick, bag.joys[j].axes, bag.joys[j].buttons);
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
            const JoySample& p = bag.joys[preroll];
            mirror.preRoll(s.stamp, mapJoystick(config.joystick, p.axes, p.buttons),
                           s.joy_receive_stamp);
          }
          mirror.setJoyReceiveTime(s.joy_receive_stamp);
        }
        if (m == 0 && s.joy_received > 0) {
          const long at = locateSeq(bag.joys, s.joy_seq, 0, s.bag_time);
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
          mirror.receiveJoy(bag.joys[j], s.joy_receive_stamp);
        }
      }
      if (last >= 0) in.joy_cursor = std::max(in.joy_cursor, last);
      in.joys_mirrored = s.joy_received;
      in.last_joy_seq = s.joy_seq;

      const GivenEstimate recorded{s.estimator_initialized, s.pose_age_s, s.state};
      mirror.step(s.stamp, use_estimator ? nullptr : &recorded, s.link, &row);
      if (!std::isfinite(first_stamp)) first_stamp = row.stamp_s;
      row.index = index;
      row.tick = s.tick;
      row.t_s = row.stamp_s - first_stamp;
      while (truth_i + 1 < bag.truth.size() && bag.truth[truth_i + 1].stamp_s <= row.stamp_s)
        ++truth_i;
      row.has_truth = !bag.truth.empty() && bag.truth[truth_i].stamp_s <= row.stamp_s;
      if (row.has_truth) row.truth_position_m = bag.truth[truth_i].position_m;

      // Compare: the estimate (when re-run), the mode, the command.
      const std::uint32_t tick = s.tick;
      const double stamp = s.stamp.toSec();
      if (use_estimator) {
        if (row.estimator_initialized != s.estimator_initialized) {
          mismatch("state.initialized", s.estimator_initialized ? "true" : "false",
                   row.estimator_initialized ? "true" : "false", tick, stamp);
        }
        const double rec[11] = {
            s.state.position_m.x(),   s.state.position_m.y(),   s.state.position_m.z(),
            s.state.velocity_mps.x(), s.state.velocity_mps.y(), s.state.velocity_mps.z(),
            s.state.yaw_rad,          s.state.tilt_rad,         s.state.roll_rad,
            s.state.pitch_rad,        s.state.attitude_age_s};
        const double rep[11] = {
            row.state.position_m.x(),   row.state.position_m.y(),   row.state.position_m.z(),
            row.state.velocity_mps.x(), row.state.velocity_mps.y(), row.state.velocity_mps.z(),
            row.state.yaw_rad,          row.state.tilt_rad,         row.state.roll_rad,
            row.state.pitch_rad,        row.state.attitude_age_s};
        static const char* const kStateFields[11] = {
            "state.position_m.x",   "state.position_m.y",   "state.position_m.z",
            "state.velocity_mps.x", "state.velocity_mps.y", "state.velocity_mps.z",
            "state.yaw_rad",        "state.tilt_rad",       "state.roll_rad",
            "state.pitch_rad",      "state.attitude_age_s"};
        for (int f = 0; f < 11; ++f) {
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

      replayed_cmds.emplace_back(s.bag_time, toTwist(row.command, config.trim));
      ReplayMismatch where;
      where.index = index;
      where.tick = tick;
      where.stamp_s = stamp;
      where.t_s = row.t_s;
      replayed_where.push_back(where);
      analyzer.add(row);
      if (on_row) on_row(row);
      ++index;
      if ((i & 255) == 0)
        options.reportProgress(0.5 + 0.5 * static_cast<double>(i) / bag.statuses.size());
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

void RecordedReplay::checkCmdVel(
    const std::vector<std::pair<ros::Time, geometry_msgs::Twist>>& replayed,
    const std::vector<ReplayMismatch>& where, ReplayComparison* cmp) const {
  if (replayed.empty() || bag.cmds.empty()) return;
  const double w = options.cmd_match_window_s;
  const double first = replayed.front().first.toSec();
  const double last = replayed.back().first.toSec();
  const double exit_gap_s = 2.0 / configs.first().rate_hz;
  const geometry_msgs::Twist zero;
  for (const CmdSample& c : bag.cmds) {
    const double t = c.bag_time.toSec();
    // cmd_vel of tick k is published just before its status: those of skipped ticks before
    // the first replayed one are left out.
    if (t < first - 1e-3 || t > last + w) continue;
    // The node's zero thrust on its way out follows its last tick with no tick after it.
    if (sameTwist(c.twist, zero)) {
      const auto next =
          std::upper_bound(replayed.begin(), replayed.end(), t,
                           [](double v, const std::pair<ros::Time, geometry_msgs::Twist>& a) {
                             return v < a.first.toSec();
                           });
      if (next == replayed.end() || next->first.toSec() > t + exit_gap_s) {
        ++cmp->cmd_vel_exit_zeros;
        continue;
      }
    }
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
    } else if (sameTwist(c.twist, zero) && t >= last - exit_gap_s) {
      // The first exit zeros can reach the recorder before the last tick's status, which
      // travels on its own connection: a zero within exit_gap_s of the last tick is one too.
      --cmp->cmd_vel_checked;
      ++cmp->cmd_vel_exit_zeros;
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

}  // namespace

void replayRecordedTicks(const ReplayOptions& options, const RecordedBag& bag,
                         const ReplayConfigs& configs, const ReplayRowCallback& on_row,
                         ReplayReport* report) {
  RecordedReplay replay{options, bag, configs, report->notes};
  replay.run(on_row, report);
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
  for (long k = 0; k < num_ticks; ++k) {
    const ros::Time now = t0 + ros::Duration(static_cast<double>(k) * period);
    while (pose_i < bag.poses.size() && bag.poses[pose_i].bag_time <= now)
      mirror.fusePose(bag.poses[pose_i++], now);
    while (joy_i < bag.joys.size() && bag.joys[joy_i].bag_time <= now) {
      mirror.receiveJoy(bag.joys[joy_i], bag.joys[joy_i].bag_time);
      ++joy_i;
    }
    mirror.step(now, nullptr, LinkObservation{}, &row);  // no status: the link is unknown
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
  report->summary = analyzer.summary();
}

}  // namespace wrapper
}  // namespace cbf_teleop
