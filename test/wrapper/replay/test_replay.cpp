// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
// Tests of the offline replay (no ROS master): bags written here with the rosbag API from a
// lock-step closed loop that runs rectifier_node's callbacks and step the way the ROS graph
// does (simulator → delayed mocap poses, pilot → joy, node timer with its own phase, recorder
// receiving everything a little later), then replayed.
#include <cbf_teleop/RectifierStatus.h>
#include <geometry_msgs/PoseStamped.h>
#include <geometry_msgs/Twist.h>
#include <gtest/gtest.h>
#include <rosbag/bag.h>
#include <sensor_msgs/Joy.h>
#include <std_msgs/String.h>
#include <topic_tools/shape_shifter.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <functional>
#include <iterator>
#include <limits>
#include <map>
#include <random>
#include <sstream>
#include <string>
#include <type_traits>
#include <vector>

#include "cbf_teleop/core/attitude_map.h"
#include "cbf_teleop/core/state_estimator.h"
#include "cbf_teleop/sim/pilot.h"
#include "cbf_teleop/sim/quadrotor_sim.h"
#include "cbf_teleop/wrapper/flight/atomic_file_writer.h"
#include "cbf_teleop/wrapper/flight/config/node_config.h"
#include "cbf_teleop/wrapper/flight/config/yaml_files.h"
#include "cbf_teleop/wrapper/flight/conversions.h"
#include "cbf_teleop/wrapper/replay/bag_replay.h"
#include "cbf_teleop/wrapper/replay/replay_bag.h"
#include "cbf_teleop/wrapper/replay/replay_writers.h"
#include "mocap_pose_msg.h"

namespace cbf_teleop {
namespace wrapper {
namespace {

std::string source(const std::string& relative) {
  return std::string(CBF_TELEOP_SOURCE_DIR) + "/" + relative;
}

std::vector<std::string> boxFiles() {
  std::vector<std::string> paths;
  for (const std::string& f : rectifierNodeFiles("box")) paths.push_back(source("config/" + f));
  return paths;
}

YAML::Node mergedTree(const std::vector<std::string>& files) {
  YAML::Node tree(YAML::NodeType::Map);
  for (const std::string& f : files) tree = mergeYaml(tree, YAML::LoadFile(f));
  return tree;
}

std::string yamlText(const YAML::Node& tree) {
  YAML::Emitter emitter;
  emitter << tree;
  return emitter.c_str();
}

NodeConfig loadConfig(const YAML::Node& tree) {
  NodeConfig config;
  const std::vector<std::string> errors = loadNodeConfig(tree, &config);
  EXPECT_TRUE(errors.empty()) << errors.front();
  return config;
}

/// A directory under $TMPDIR (or /tmp), removed with its files at the end.
class TempDir {
 public:
  TempDir() {
    const char* tmp = std::getenv("TMPDIR");
    std::string pattern = std::string(tmp != nullptr ? tmp : "/tmp") + "/test_replay.XXXXXX";
    path_ = ::mkdtemp(&pattern[0]) != nullptr ? pattern : "";
  }
  ~TempDir() {
    if (!path_.empty()) std::system(("rm -rf '" + path_ + "'").c_str());
  }
  std::string file(const std::string& name) const { return path_ + "/" + name; }

 private:
  std::string path_;
};

/// ROS time of the lock-step clock [µs since the start of the flight].
ros::Time rosTime(std::int64_t us) {
  return ros::Time(1000 + static_cast<std::uint32_t>(us / 1000000),
                   static_cast<std::uint32_t>((us % 1000000) * 1000));
}

/// rectifier_node's callbacks and step (rectifier_node.cpp), written out again here so that the
/// replay is checked against an implementation of its own.
class EmulatedNode {
 public:
  explicit EmulatedNode(const NodeConfig& config)
      : config_(config),
        rectifier_(config.rectifier.rectifier, config.rectifier.barriers),
        estimator_(config.rectifier.estimator),
        supervisor_(config.supervisor, config.rectifier.rectifier.thrust_map,
                    config.rectifier.rectifier.acceleration_map.mass_kg, true) {}

  void joy(const sensor_msgs::Joy& msg, const ros::Time& now) {
    ++joy_received_;
    ++joy_this_tick_;
    joy_seq_ = msg.header.seq;
    JoystickReading r = mapJoystick(config_.joystick, msg.axes, msg.buttons);
    if (!r.valid) return;
    r.arm = r.arm || (joy_pending_ && reading_.arm);
    r.disarm = r.disarm || (joy_pending_ && reading_.disarm);
    r.emergency = r.emergency || (joy_pending_ && reading_.emergency);
    reading_ = r;
    joy_pending_ = true;
    joy_receive_ = now;
  }

  void pose(const geometry_msgs::PoseStamped& msg) { pending_.push_back(msg); }

  /// A node that has been running for a while: its counters start there.
  void startCounters(std::uint32_t tick, std::uint32_t poses_fused, std::uint32_t joy_received) {
    tick_ = tick;
    poses_fused_ = poses_fused;
    joy_received_ = joy_received;
  }

  cbf_teleop::RectifierStatus step(const ros::Time& now) {
    for (const geometry_msgs::PoseStamped& p : pending_) {
      estimator_.addPose(p.header.stamp.toSec(), toEigen(p.pose.position),
                         toEigen(p.pose.orientation));
      ++poses_fused_;
      pose_seq_ = p.header.seq;
    }
    pending_.clear();
    const double t = now.toSec();
    SupervisorInputs in;
    in.joystick = joy_pending_ ? &reading_ : nullptr;
    in.joystick_receive_s = joy_receive_.toSec();
    in.estimator_initialized = estimator_.initialized();
    in.pose_age_s = estimator_.ageS(t);
    if (std::isfinite(in.pose_age_s)) {  // as SupervisedRectifier: whenever there is a pose
      in.state = estimator_.predict(t + config_.rectifier.latency_compensation_s);
    }
    joy_pending_ = false;
    const SupervisorDecision& pre = supervisor_.preStep(t, in);
    if (pre.just_armed) rectifier_.reset();
    const bool rectify = pre.rectify;
    const CrazyflieCommand input = pre.command;
    if (rectify) rectifier_.step(input, in.state, t, &result_);
    const SupervisorDecision& out = supervisor_.postStep(rectify ? &result_ : nullptr);

    cbf_teleop::RectifierStatus s;
    s.header.stamp = now;
    s.mode = static_cast<std::uint8_t>(out.mode);
    s.joy_receive_stamp = joy_receive_;
    s.pose_age_s = in.pose_age_s;
    s.tick = tick_++;
    s.poses_fused = poses_fused_;
    s.pose_seq = pose_seq_;
    s.joy_received = joy_received_;
    s.joy_received_this_tick = joy_this_tick_;
    s.joy_seq = joy_seq_;
    s.estimator_initialized = in.estimator_initialized;
    if (std::isfinite(in.pose_age_s)) {  // as toStatusMsg()
      s.position.x = in.state.position_m.x();
      s.position.y = in.state.position_m.y();
      s.position.z = in.state.position_m.z();
      s.velocity.x = in.state.velocity_mps.x();
      s.velocity.y = in.state.velocity_mps.y();
      s.velocity.z = in.state.velocity_mps.z();
      s.yaw_rad = in.state.yaw_rad;
      s.tilt_rad = in.state.tilt_rad;
      s.measured_roll_rad = in.state.roll_rad;
      s.measured_pitch_rad = in.state.pitch_rad;
      s.attitude_age_s = in.state.attitude_age_s;
    }
    s.roll_rad = out.command.roll_rad;
    s.pitch_rad = out.command.pitch_rad;
    s.yaw_rate_radps = out.command.yaw_rate_radps;
    s.thrust_pwm = out.command.thrust_pwm;
    s.overridden = rectify && result_.overridden;
    joy_this_tick_ = 0;
    return s;
  }

 private:
  NodeConfig config_;
  Rectifier rectifier_;
  StateEstimator estimator_;
  FlightSupervisor supervisor_;
  RectifierResult result_;
  std::vector<geometry_msgs::PoseStamped> pending_;
  bool joy_pending_ = false;
  JoystickReading reading_;
  ros::Time joy_receive_;
  std::uint32_t tick_ = 0, poses_fused_ = 0, pose_seq_ = 0;
  std::uint32_t joy_received_ = 0, joy_this_tick_ = 0, joy_seq_ = 0;
};

/// What `rosbag record` gets of the flight.
struct Recording {
  double duration_s = 12.0;
  PilotProfile profile = PilotProfile::kWallPusher;
  std::int64_t recorder_start_us = 0;  ///< Messages received before are not in the bag.
  std::int64_t status_start_us = 0;    ///< ~status connects later than the other topics.
  std::int64_t status_gap_from_us = -1, status_gap_to_us = -1;  ///< Statuses lost in between.
  bool joy = true, status = true, config = true;
  int invalid_joy_every = 0;  ///< Every n-th joy message has too few axes (the node rejects it).
  /// The node's subscriber queues drop every n-th pose / joy message (a stalled node).
  int node_drops_pose_every = 0;
  int node_drops_joy_every = 0;
  /// The recorder loses the joy messages published in between [µs].
  std::int64_t recorder_loses_joy_from_us = -1, recorder_loses_joy_to_us = -1;
  /// Zero cmd_vel messages at 100 Hz after the last tick: RectifierNode::publishZeroOnExit().
  int exit_zeros = 0;
  std::int64_t stray_zero_at_us = -1;  ///< One zero cmd_vel that no tick sent, at this time.
  std::int64_t stray_cmd_at_us = -1;   ///< One cmd_vel in flight that no tick sent.
  /// The node's tick, pose and joy counters and the publishers' header.seq start here (a node
  /// and drivers that have run for a long time: the uint32 counters wrap at 2^32).
  std::uint32_t tick_start = 0, poses_fused_start = 0, joy_received_start = 0, seq_start = 0;
  /// Per topic: what the recorder received before start or after stop is not in the bag [µs]
  /// (a recording started or stopped while the node ran: rosbag starts and stops its topics at
  /// slightly different moments). The latched config is recorded whenever the recorder starts.
  std::map<std::string, std::int64_t> topic_start_us, topic_stop_us;
  /// Writes a status into the bag in place of bag.write() (another version's definition).
  std::function<void(rosbag::Bag*, const std::string&, const ros::Time&,
                     const cbf_teleop::RectifierStatus&)>
      write_status;

  /// Whether the recorder has a message of `topic` it received at `us`.
  bool records(const std::string& topic, std::int64_t us) const {
    const auto start = topic_start_us.find(topic);
    const auto stop = topic_stop_us.find(topic);
    return us >= recorder_start_us && (start == topic_start_us.end() || us >= start->second) &&
           (stop == topic_stop_us.end() || us <= stop->second);
  }
};

/// One input the node received, or one of its ticks, for re-running it with another config.
struct NodeEvent {
  enum Kind { kPose, kJoy, kTick } kind;
  std::int64_t us;
  geometry_msgs::PoseStamped pose;
  sensor_msgs::Joy joy;
};

struct Flight {
  std::vector<cbf_teleop::RectifierStatus> ticks;  ///< Every tick the node made.
  std::vector<NodeEvent> events;
  long armed_ticks = 0;
  long overridden_ticks = 0;
};

/// Flies box/wall_pusher in lock step (100 µs clock) and writes the bag.
Flight fly(const std::string& bag_path, const NodeConfig& config, const std::string& config_yaml,
           const Recording& rec) {
  Flight flight;
  QuadrotorSimParams sim_params = crazyflie2SimParams();
  QuadrotorSim sim(sim_params);
  sim.reset(Eigen::Vector3d::Zero(), 0.0, 0.0);
  PilotParams pilot_params =
      crazyfliePilotParams(rec.profile, paperPilotScene(PilotSceneKind::kBox), 3);
  Pilot pilot(pilot_params);
  EmulatedNode node(config);
  node.startCounters(rec.tick_start, rec.poses_fused_start, rec.joy_received_start);
  rosbag::Bag bag(bag_path, rosbag::bagmode::Write);

  // Deliveries in order of arrival: (time [µs], action).
  std::multimap<std::int64_t, std::function<void()>> events;
  auto record = [&](std::int64_t us, const std::string& topic, auto msg) {
    if (!rec.records(topic, us)) return;
    events.emplace(us, [&bag, &rec, us, topic, msg]() {
      if constexpr (std::is_same<decltype(msg), cbf_teleop::RectifierStatus>::value) {
        if (rec.write_status) {
          rec.write_status(&bag, topic, rosTime(us), msg);
          return;
        }
      }
      bag.write(topic, rosTime(us), msg);
    });
  };
  const int axes = config.joystick.requiredAxes();
  const int buttons = config.joystick.requiredButtons();
  std::uint32_t pose_seq = rec.seq_start, joy_seq = rec.seq_start;
  bool config_written = false;
  const std::int64_t end_us = static_cast<std::int64_t>(rec.duration_s * 1e6);
  for (std::int64_t us = 0; us <= end_us; us += 100) {
    const double t = static_cast<double>(us) * 1e-6;
    sim.stepTo(t);
    MocapSample sample;
    while (sim.popMocap(t, &sample)) {
      geometry_msgs::PoseStamped pose = test::mocapPoseMsg(
          ros::Time(1000.0 + sample.delivery_time_s), sample.position_m, sample.orientation);
      pose.header.seq = pose_seq++;
      const bool node_drops =
          rec.node_drops_pose_every > 0 && pose.header.seq % rec.node_drops_pose_every == 7;
      if (!node_drops)
        events.emplace(us + 300, [&, us, pose]() {
          node.pose(pose);
          flight.events.push_back(NodeEvent{NodeEvent::kPose, us + 300, pose, {}});
        });
      record(us + 500, "/pose", pose);
    }
    if (us % 1000 == 0) {
      const QuadrotorState& truth = sim.state();
      const PilotOutput out =
          pilot.update(t, observeVehicle(truth.position_m, truth.velocity_mps, truth.orientation));
      if (out.new_sample) {
        sensor_msgs::Joy joy;
        joy.header.seq = joy_seq++;
        joy.header.stamp = rosTime(us);
        joy.axes.assign(axes, 0.0f);
        joy.buttons.assign(buttons, 0);
        encodeJoystick(config.joystick, out.command, out.arm, out.disarm, out.emergency,
                       joy.axes.data(), axes, joy.buttons.data(), buttons);
        if (rec.invalid_joy_every > 0 && joy_seq % rec.invalid_joy_every == 0) joy.axes.resize(2);
        const bool node_drops =
            rec.node_drops_joy_every > 0 && joy.header.seq % rec.node_drops_joy_every == 5;
        if (!node_drops)
          events.emplace(us + 200, [&, us, joy]() {
            node.joy(joy, rosTime(us + 200));
            flight.events.push_back(NodeEvent{NodeEvent::kJoy, us + 200, {}, joy});
          });
        const bool lost = us >= rec.recorder_loses_joy_from_us && us < rec.recorder_loses_joy_to_us;
        if (rec.joy && !lost) record(us + 400, "/joy", joy);
      }
    }
    if (us >= 3700 && (us - 3700) % 10000 == 0) {
      events.emplace(us, [&, us]() {
        const cbf_teleop::RectifierStatus s = node.step(rosTime(us));
        flight.events.push_back(NodeEvent{NodeEvent::kTick, us, {}, {}});
        flight.ticks.push_back(s);
        const CrazyflieCommand c{s.roll_rad, s.pitch_rad, s.yaw_rate_radps, s.thrust_pwm};
        sim.setCommand(c, static_cast<double>(us) * 1e-6);
        flight.armed_ticks += s.mode == cbf_teleop::RectifierStatus::MODE_ARMED ? 1 : 0;
        flight.overridden_ticks += s.overridden ? 1 : 0;
        record(us + 200, "/cmd_vel", toTwist(c));
        const bool in_gap = us >= rec.status_gap_from_us && us < rec.status_gap_to_us;
        if (rec.status && us + 300 >= rec.status_start_us && !in_gap) {
          record(us + 300, "/rectifier_node/status", s);
        }
      });
    }
    const auto config_start = rec.topic_start_us.find("/rectifier_node/config");
    const std::int64_t config_from_us = std::max(
        rec.recorder_start_us, config_start == rec.topic_start_us.end() ? 0 : config_start->second);
    if (rec.config && !config_written && us >= config_from_us) {
      config_written = true;
      std_msgs::String text;
      text.data = config_yaml;
      if (rec.records("/rectifier_node/config", us + 100)) {
        events.emplace(us + 100, [&bag, us, text]() {
          bag.write("/rectifier_node/config", rosTime(us + 100), text);
        });
      }
    }
    while (!events.empty() && events.begin()->first <= us) {
      const auto action = events.begin()->second;
      events.erase(events.begin());
      action();
    }
    if (us == rec.stray_zero_at_us) record(us + 50, "/cmd_vel", geometry_msgs::Twist());
    if (us == rec.stray_cmd_at_us) {
      geometry_msgs::Twist stray;
      stray.linear.z = 12345.0;
      record(us + 50, "/cmd_vel", stray);
    }
  }
  for (int k = 0; k < rec.exit_zeros; ++k) {
    const std::int64_t us = end_us + 1000 + 10000 * k;
    if (rec.records("/cmd_vel", us)) bag.write("/cmd_vel", rosTime(us), geometry_msgs::Twist());
  }
  bag.close();
  return flight;
}

struct Replayed {
  ReplayError error = ReplayError::kNone;
  std::string message;
  ReplayReport report;
  std::vector<ReplayRow> rows;
};

Replayed replay(const ReplayOptions& options) {
  Replayed r;
  BagReplay replay(options);
  r.error = replay.load();
  r.message = replay.errorMessage();
  if (r.error != ReplayError::kNone) return r;
  r.report = replay.run([&r](const ReplayRow& row) { r.rows.push_back(row); });
  return r;
}

ReplayOptions optionsFor(const std::string& bag) {
  ReplayOptions o;
  o.bag_path = bag;
  return o;
}

class ReplayTest : public ::testing::Test {
 protected:
  void SetUp() override {
    tree_ = mergedTree(boxFiles());
    config_ = loadConfig(tree_);
  }
  YAML::Node tree_;
  NodeConfig config_;
  TempDir dir_;
};

TEST_F(ReplayTest, ReplaysAFlightRecordedFromTheStartBitForBitWithTheEstimator) {
  const std::string bag = dir_.file("full.bag");
  Recording rec;
  rec.invalid_joy_every = 37;
  rec.node_drops_pose_every = 97;  // the replay must skip the same poses and joy messages
  rec.node_drops_joy_every = 53;
  const Flight flight = fly(bag, config_, yamlText(tree_), rec);
  ASSERT_GT(flight.armed_ticks, 500);
  ASSERT_GT(flight.overridden_ticks, 50) << "the wall pusher must make the rectifier work";

  const Replayed r = replay(optionsFor(bag));
  ASSERT_EQ(r.error, ReplayError::kNone) << r.message;
  const ReplayComparison& c = r.report.comparison;
  EXPECT_TRUE(c.matched()) << c.first.field << " at tick " << c.first.tick << ": recorded "
                           << c.first.recorded << ", replayed " << c.first.replayed;
  EXPECT_EQ(r.report.state_source, "estimator");
  EXPECT_EQ(c.ticks_compared, static_cast<long>(flight.ticks.size()));
  EXPECT_EQ(c.cmd_vel_matched, c.cmd_vel_checked);
  EXPECT_GT(c.cmd_vel_checked, 1000);
  EXPECT_EQ(r.report.skipped_ticks, 0);
  ASSERT_EQ(r.rows.size(), flight.ticks.size());
  for (std::size_t i = 0; i < r.rows.size(); ++i) {
    ASSERT_EQ(r.rows[i].tick, flight.ticks[i].tick);
    ASSERT_EQ(r.rows[i].command.roll_rad, flight.ticks[i].roll_rad) << i;
    ASSERT_EQ(r.rows[i].command.pitch_rad, flight.ticks[i].pitch_rad) << i;
    ASSERT_EQ(r.rows[i].command.yaw_rate_radps, flight.ticks[i].yaw_rate_radps) << i;
    ASSERT_EQ(r.rows[i].command.thrust_pwm, flight.ticks[i].thrust_pwm) << i;
  }
  EXPECT_EQ(r.report.summary.armed_ticks, flight.armed_ticks);
  EXPECT_EQ(r.report.summary.overridden_ticks, flight.overridden_ticks);
  EXPECT_EQ(r.report.summary.flights, 1);
  EXPECT_GT(r.report.summary.expertise.acceleration_m2ps4, 0.0);
  bool noted = false;
  for (const std::string& n : r.report.notes) noted |= n.find("dropped") != std::string::npos;
  EXPECT_TRUE(noted) << "the node's dropped messages are reported";
}

TEST_F(ReplayTest, TheNodesZeroThrustOnItsWayOutIsNotAMismatchAZeroInFlightIs) {
  const std::string bag = dir_.file("exit.bag");
  Recording rec;
  rec.duration_s = 6.0;
  rec.exit_zeros = 50;  // node.shutdown_zero_s 0.5 at 100 Hz
  const Flight flight = fly(bag, config_, yamlText(tree_), rec);
  ASSERT_EQ(flight.ticks.back().mode, cbf_teleop::RectifierStatus::MODE_ARMED);
  const Replayed r = replay(optionsFor(bag));
  ASSERT_EQ(r.error, ReplayError::kNone) << r.message;
  const ReplayComparison& c = r.report.comparison;
  EXPECT_TRUE(c.matched()) << c.first.field << ": recorded " << c.first.recorded << ", replayed "
                           << c.first.replayed;
  EXPECT_EQ(c.cmd_vel_exit_zeros, 50);
  EXPECT_EQ(c.cmd_vel_matched, c.cmd_vel_checked);

  // A zero that a tick is about to follow is compared like any other.
  const std::string stray = dir_.file("stray.bag");
  rec.stray_zero_at_us = 5000000;
  fly(stray, config_, yamlText(tree_), rec);
  const Replayed s = replay(optionsFor(stray));
  ASSERT_EQ(s.error, ReplayError::kNone) << s.message;
  EXPECT_FALSE(s.report.comparison.matched());
  EXPECT_EQ(s.report.comparison.first.field, "cmd_vel");
  EXPECT_EQ(s.report.comparison.cmd_vel_exit_zeros, 50);
}

/// Every topic's recording starts (start) or stops (!start) within 40 ms of `cut_us`, in a
/// random order, as rosbag's subscriptions do when it is started, or stopped with Ctrl-C.
void cutRecording(std::int64_t cut_us, bool start, std::mt19937_64* rng, Recording* rec) {
  std::uniform_int_distribution<std::int64_t> jitter_us(-40000, 40000);
  for (const char* topic :
       {"/joy", "/pose", "/cmd_vel", "/rectifier_node/status", "/rectifier_node/config"}) {
    (start ? rec->topic_start_us : rec->topic_stop_us)[topic] = cut_us + jitter_us(*rng);
  }
}

std::string firstMismatch(const ReplayComparison& c) {
  return c.first.field + " at tick " + std::to_string(c.first.tick) + ": recorded " +
         c.first.recorded + ", replayed " + c.first.replayed;
}

TEST_F(ReplayTest, ARecordingCutAtRandomMomentsIsNotAMismatch) {
  // Recordings of one flight stopped (and some started) at random moments, each topic a few
  // ms apart: what cannot be checked (commands after the last status, ticks whose input's
  // recording had ended, ticks before the node is seen disarmed) is a note, never a mismatch.
  std::mt19937_64 rng(21);
  std::uniform_int_distribution<std::int64_t> moment_us(200000, 7800000);
  long cut_ticks = 0, unchecked_cmds = 0, stopped_armed = 0;
  for (int trial = 0; trial < 12; ++trial) {
    Recording rec;
    rec.duration_s = 8.0;
    std::int64_t start_us = moment_us(rng), stop_us = moment_us(rng);
    if (start_us > stop_us) std::swap(start_us, stop_us);
    const int kind = trial % 3;  // 0: stopped, 1: started, 2: started and stopped
    if (kind != 1) cutRecording(stop_us, false, &rng, &rec);
    if (kind != 0) cutRecording(start_us, true, &rng, &rec);
    const std::string bag = dir_.file("cut_" + std::to_string(trial) + ".bag");
    const Flight flight = fly(bag, config_, yamlText(tree_), rec);
    const Replayed r = replay(optionsFor(bag));
    ASSERT_EQ(r.error, ReplayError::kNone) << r.message;
    const ReplayComparison& c = r.report.comparison;
    EXPECT_FALSE(c.has_mismatch) << "trial " << trial << " (kind " << kind << ", " << start_us
                                 << " to " << stop_us << " us): " << firstMismatch(c);
    EXPECT_EQ(c.cmd_vel_matched, c.cmd_vel_checked) << trial;
    cut_ticks += c.ticks_after_recording_end;
    unchecked_cmds += c.cmd_vel_unchecked;
    if (kind == 0) {
      // From the node's first tick: everything before the cut is checked.
      EXPECT_TRUE(c.matched()) << trial << ": " << c.message;
      EXPECT_GT(c.ticks_compared, (stop_us - 100000) / 10000 - c.ticks_after_recording_end)
          << trial;
      // The node's ticks are at 3.7 ms + 10 ms·k: the one at the cut.
      const std::size_t at = static_cast<std::size_t>((stop_us - 3700) / 10000);
      ASSERT_LT(at, flight.ticks.size());
      stopped_armed += flight.ticks[at].mode == cbf_teleop::RectifierStatus::MODE_ARMED ? 1 : 0;
    }
  }
  // The trials cover both ends: inputs whose recording ended before a status, and commands
  // after the last status; and recordings stopped while ARMED.
  EXPECT_GT(cut_ticks, 0);
  EXPECT_GT(unchecked_cmds, 0);
  EXPECT_GT(stopped_armed, 0);

  // What a lab saw: ~status stopped 50 ms before the other topics, in flight; the cmd_vel
  // after it are not checked, everything before is.
  Recording rec;
  rec.duration_s = 8.0;
  for (const char* topic : {"/joy", "/pose", "/cmd_vel", "/rectifier_node/config"}) {
    rec.topic_stop_us[topic] = 7000000;
  }
  rec.topic_stop_us["/rectifier_node/status"] = 6950000;
  const std::string bag = dir_.file("status_first.bag");
  const Flight flight = fly(bag, config_, yamlText(tree_), rec);
  ASSERT_EQ(flight.ticks[695].mode, cbf_teleop::RectifierStatus::MODE_ARMED);
  const Replayed r = replay(optionsFor(bag));
  ASSERT_EQ(r.error, ReplayError::kNone) << r.message;
  const ReplayComparison& c = r.report.comparison;
  EXPECT_TRUE(c.matched()) << firstMismatch(c);
  EXPECT_GE(c.cmd_vel_unchecked, 4);
  EXPECT_EQ(c.cmd_vel_matched, c.cmd_vel_checked);
  EXPECT_EQ(c.ticks_compared, 695);
}

TEST_F(ReplayTest, ACutRecordingStillReportsADifferenceBeforeItsEnd) {
  std::mt19937_64 rng(3);
  Recording rec;
  rec.duration_s = 8.0;
  cutRecording(6500000, false, &rng, &rec);
  rec.stray_cmd_at_us = 5000000;  // a command no tick sent, 1.5 s before the cut
  const std::string bag = dir_.file("cut_stray.bag");
  fly(bag, config_, yamlText(tree_), rec);
  const Replayed r = replay(optionsFor(bag));
  ASSERT_EQ(r.error, ReplayError::kNone) << r.message;
  ASSERT_TRUE(r.report.comparison.has_mismatch);
  EXPECT_EQ(r.report.comparison.first.field, "cmd_vel");
  EXPECT_NE(r.report.comparison.first.recorded.find("12345"), std::string::npos);

  // And a changed configuration on a cut recording is a mismatch at a command (the wall
  // pusher's first push, where the changed barrier acts, is 10 s in).
  rec.stray_cmd_at_us = -1;
  rec.duration_s = 12.0;
  rec.topic_stop_us.clear();
  cutRecording(11500000, false, &rng, &rec);
  const std::string cut = dir_.file("cut_only.bag");
  fly(cut, config_, yamlText(tree_), rec);
  const std::string overlay = dir_.file("poles.yaml");
  std::ofstream(overlay) << "rectifier:\n  braking:\n    horizontal_rate_per_s: 4.0\n";
  ReplayOptions o = optionsFor(cut);
  o.config_files = boxFiles();
  o.config_files.push_back(overlay);
  const Replayed changed = replay(o);
  ASSERT_EQ(changed.error, ReplayError::kNone) << changed.message;
  ASSERT_TRUE(changed.report.comparison.has_mismatch);
  EXPECT_EQ(changed.report.comparison.first.field.rfind("command.", 0), 0u)
      << changed.report.comparison.first.field;
}

TEST_F(ReplayTest, CountersAndSequenceNumbersWrappingAt2To32ReplayBitForBit) {
  // A node up for long enough that its uint32 tick counter wraps in flight (497 days at
  // 100 Hz, 50 days stepping on 1 kHz poses): the same run of the node, not a restart.
  Recording rec;
  rec.duration_s = 6.0;
  rec.tick_start = 0xffffffffu - 400;  // wraps at 4 s, in the take-off
  const std::string ticks = dir_.file("tick_wrap.bag");
  const Flight flight = fly(ticks, config_, yamlText(tree_), rec);
  ASSERT_LT(flight.ticks.back().tick, 1000u);
  Replayed r = replay(optionsFor(ticks));
  ASSERT_EQ(r.error, ReplayError::kNone) << r.message;
  EXPECT_TRUE(r.report.comparison.matched()) << firstMismatch(r.report.comparison);
  EXPECT_EQ(r.report.state_source, "estimator");
  EXPECT_EQ(r.report.comparison.ticks_compared, static_cast<long>(flight.ticks.size()));
  for (const std::string& n : r.report.notes) {
    EXPECT_EQ(n.find("restarted"), std::string::npos) << n;
  }

  // The node's pose and joy counters and the publishers' header.seq wrap (the mocap and the
  // gamepad drivers, too, have run for long).
  rec.tick_start = 0;
  rec.poses_fused_start = 0xffffffffu - 150;
  rec.joy_received_start = 0xffffffffu - 30;
  rec.seq_start = 0xffffffffu - 200;
  rec.invalid_joy_every = 37;
  const std::string counts = dir_.file("count_wrap.bag");
  const Flight second = fly(counts, config_, yamlText(tree_), rec);
  r = replay(optionsFor(counts));
  ASSERT_EQ(r.error, ReplayError::kNone) << r.message;
  EXPECT_TRUE(r.report.comparison.matched()) << firstMismatch(r.report.comparison);
  EXPECT_EQ(r.report.comparison.ticks_compared, static_cast<long>(second.ticks.size()));
  EXPECT_EQ(r.report.comparison.cmd_vel_matched, r.report.comparison.cmd_vel_checked);
}

TEST_F(ReplayTest, ABagStartedLateReplaysBitForBitOnTheRecordedEstimate) {
  // The recorder misses the first 0.35 s of poses and the node's first statuses, as with
  // `rosbag record` started together with sim.launch.
  const std::string bag = dir_.file("late.bag");
  Recording rec;
  rec.recorder_start_us = 350000;
  rec.status_start_us = 500000;
  const Flight flight = fly(bag, config_, yamlText(tree_), rec);
  const Replayed r = replay(optionsFor(bag));
  ASSERT_EQ(r.error, ReplayError::kNone) << r.message;
  const ReplayComparison& c = r.report.comparison;
  EXPECT_TRUE(c.matched()) << c.first.field << " at tick " << c.first.tick;
  EXPECT_EQ(r.report.state_source, "recorded");
  EXPECT_GT(c.ticks_compared, static_cast<long>(flight.ticks.size()) - 60);
  ASSERT_FALSE(r.rows.empty());
  EXPECT_GT(r.rows.front().tick, 0u);
}

TEST_F(ReplayTest, MissingStatusesWhileDisarmedResynchroniseWhileArmedAreAMismatch) {
  Recording rec;
  rec.status_gap_from_us = 300000;  // disarmed: the pilot arms at 1 s
  rec.status_gap_to_us = 400000;
  const std::string bag = dir_.file("gap_disarmed.bag");
  fly(bag, config_, yamlText(tree_), rec);
  Replayed r = replay(optionsFor(bag));
  ASSERT_EQ(r.error, ReplayError::kNone) << r.message;
  EXPECT_TRUE(r.report.comparison.matched()) << r.report.comparison.first.field;

  rec.status_gap_from_us = 7000000;  // armed, flying
  rec.status_gap_to_us = 7050000;
  const std::string bag2 = dir_.file("gap_armed.bag");
  fly(bag2, config_, yamlText(tree_), rec);
  r = replay(optionsFor(bag2));
  ASSERT_EQ(r.error, ReplayError::kNone) << r.message;
  const ReplayComparison& c = r.report.comparison;
  EXPECT_TRUE(c.has_mismatch);
  EXPECT_EQ(c.first.field, "ticks");
  EXPECT_NEAR(c.first.stamp_s, rosTime(7050000).toSec(), 0.011);
}

TEST_F(ReplayTest, JoyMessagesLostByTheRecorderResynchroniseWhileDisarmedAreAMismatchArmed) {
  Recording rec;
  rec.recorder_loses_joy_from_us = 200000;  // disarmed
  rec.recorder_loses_joy_to_us = 300000;
  const std::string bag = dir_.file("joy_lost_disarmed.bag");
  fly(bag, config_, yamlText(tree_), rec);
  Replayed r = replay(optionsFor(bag));
  ASSERT_EQ(r.error, ReplayError::kNone) << r.message;
  EXPECT_TRUE(r.report.comparison.matched()) << r.report.comparison.first.field;
  EXPECT_GT(r.report.skipped_ticks, 5);

  rec.recorder_loses_joy_from_us = 6000000;  // armed, flying
  rec.recorder_loses_joy_to_us = 6030000;
  const std::string bag2 = dir_.file("joy_lost_armed.bag");
  fly(bag2, config_, yamlText(tree_), rec);
  r = replay(optionsFor(bag2));
  ASSERT_EQ(r.error, ReplayError::kNone) << r.message;
  EXPECT_TRUE(r.report.comparison.has_mismatch);
  EXPECT_EQ(r.report.comparison.first.field, "inputs.joy");
  EXPECT_NEAR(r.report.comparison.first.stamp_s, rosTime(6000000).toSec(), 0.011);
}

TEST_F(ReplayTest, AChangedConfigurationIsAMismatchAtTheFirstTickItChanges) {
  const std::string bag = dir_.file("poles.bag");
  const Flight flight = fly(bag, config_, yamlText(tree_), Recording());

  // A stiffer horizontal braking barrier, as an overlay file after the shipped ones.
  const std::string overlay = dir_.file("poles.yaml");
  {
    std::ofstream f(overlay);
    f << "rectifier:\n  braking:\n    horizontal_rate_per_s: 4.0\n";
  }
  std::vector<std::string> files = boxFiles();
  files.push_back(overlay);
  const NodeConfig changed = loadConfig(mergedTree(files));

  // Where it must first differ: the same inputs at the same times through a node with the
  // changed configuration.
  EmulatedNode other(changed);
  long expected_tick = -1;
  std::size_t k = 0;
  for (const NodeEvent& e : flight.events) {
    if (e.kind == NodeEvent::kPose) other.pose(e.pose);
    if (e.kind == NodeEvent::kJoy) other.joy(e.joy, rosTime(e.us));
    if (e.kind != NodeEvent::kTick) continue;
    const cbf_teleop::RectifierStatus s = other.step(rosTime(e.us));
    const cbf_teleop::RectifierStatus& was = flight.ticks[k++];
    if (expected_tick < 0 &&
        (s.roll_rad != was.roll_rad || s.pitch_rad != was.pitch_rad ||
         s.thrust_pwm != was.thrust_pwm || s.yaw_rate_radps != was.yaw_rate_radps)) {
      expected_tick = was.tick;
    }
  }
  ASSERT_GT(expected_tick, 0) << "the barrier's rate must matter in this flight";

  ReplayOptions o = optionsFor(bag);
  o.config_files = files;
  const Replayed r = replay(o);
  ASSERT_EQ(r.error, ReplayError::kNone) << r.message;
  const ReplayComparison& c = r.report.comparison;
  ASSERT_TRUE(c.has_mismatch);
  EXPECT_FALSE(c.matched());
  EXPECT_EQ(c.first.tick, static_cast<std::uint32_t>(expected_tick));
  EXPECT_EQ(c.first.field.rfind("command.", 0), 0u) << c.first.field;
  EXPECT_NE(c.first.recorded, c.first.replayed);
  EXPECT_GT(c.ticks_mismatched, 0);
  ASSERT_FALSE(r.report.config_differences.empty());
  EXPECT_NE(r.report.config_differences.front().find("rectifier.braking.horizontal_rate_per_s"),
            std::string::npos)
      << r.report.config_differences.front();

  // The same files without the overlay are the recorded configuration: no difference.
  o.config_files = boxFiles();
  const Replayed same = replay(o);
  ASSERT_EQ(same.error, ReplayError::kNone) << same.message;
  EXPECT_TRUE(same.report.comparison.matched());
  EXPECT_TRUE(same.report.config_differences.empty()) << same.report.config_differences.front();
}

TEST_F(ReplayTest, ACorruptOrMissingBagIsTheDocumentedError) {
  const std::string bag = dir_.file("cut.bag");
  Recording rec;
  rec.duration_s = 3.0;
  fly(bag, config_, yamlText(tree_), rec);
  // Cut off in the middle, as a recorder killed with SIGKILL leaves it.
  std::ifstream in(bag, std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  ASSERT_GT(bytes.size(), 10000u);
  const std::string cut = dir_.file("cut_half.bag");
  std::ofstream(cut, std::ios::binary) << bytes.substr(0, bytes.size() / 2);
  Replayed r = replay(optionsFor(cut));
  EXPECT_EQ(r.error, ReplayError::kCorruptBag);
  EXPECT_NE(r.message.find("cut_half.bag"), std::string::npos) << r.message;

  // A header field whose length runs past its header (what fuzz_bag found: Debian's rosbag
  // read past the end of the header): refused before rosbag parses it. The first record starts
  // after the 13-byte magic; its header's first field length is at byte 17.
  std::string bad_field = bytes;
  const std::uint32_t huge = 0x7fffff00u;
  std::memcpy(&bad_field[17], &huge, 4);
  const std::string field = dir_.file("bad_field.bag");
  std::ofstream(field, std::ios::binary) << bad_field;
  r = replay(optionsFor(field));
  EXPECT_EQ(r.error, ReplayError::kCorruptBag) << r.message;
  EXPECT_NE(r.message.find("header field runs past its header"), std::string::npos) << r.message;

  // The same with the magic corrupt too: rosbag scans its first line as "#ROS%s V%d.%d", so
  // "#ROS<AG V2.0" still opens as format 2.0 and must be walked all the same.
  std::string bad_magic = bad_field;
  bad_magic[4] = '<';
  const std::string magic = dir_.file("bad_magic.bag");
  std::ofstream(magic, std::ios::binary) << bad_magic;
  r = replay(optionsFor(magic));
  EXPECT_EQ(r.error, ReplayError::kCorruptBag) << r.message;
  EXPECT_NE(r.message.find("header field runs past its header"), std::string::npos) << r.message;

  // A first line that scans as another format is refused by name (format 1.2 reads headers
  // through the same parser).
  std::string old_format = bytes;
  old_format.replace(0, 13, "#ROSRECORD V1.2\n");
  const std::string old_bag = dir_.file("format_1_2.bag");
  std::ofstream(old_bag, std::ios::binary) << old_format;
  r = replay(optionsFor(old_bag));
  EXPECT_EQ(r.error, ReplayError::kCorruptBag) << r.message;
  EXPECT_NE(r.message.find("rosbag format 1.2"), std::string::npos) << r.message;

  // A record whose length claims more than the file holds (fuzz_bag: rosbag allocated the
  // 2 GB the first record claimed): refused before rosbag reads it.
  const std::string claims = dir_.file("claims_2gb.bag");
  {
    std::string b = bytes.substr(0, 13);  // the magic
    const std::uint32_t two_gb = 0x80000000u;
    b.append(reinterpret_cast<const char*>(&two_gb), 4);
    b.append("op=\x03", 4);
    std::ofstream(claims, std::ios::binary) << b;
  }
  r = replay(optionsFor(claims));
  EXPECT_EQ(r.error, ReplayError::kCorruptBag) << r.message;
  EXPECT_NE(r.message.find("runs past the end of the file"), std::string::npos) << r.message;

  // A chunk whose uncompressed size is not its length (rosbag would allocate the size).
  std::string big_chunk = bytes;
  const std::size_t compression = big_chunk.find("compression=none");
  ASSERT_NE(compression, std::string::npos);
  const std::size_t size_field = big_chunk.find("size=", compression);
  ASSERT_NE(size_field, std::string::npos);
  const std::uint32_t huge_size = 0xfffffff0u;
  std::memcpy(&big_chunk[size_field + 5], &huge_size, 4);
  const std::string chunk = dir_.file("big_chunk.bag");
  std::ofstream(chunk, std::ios::binary) << big_chunk;
  r = replay(optionsFor(chunk));
  EXPECT_EQ(r.error, ReplayError::kCorruptBag) << r.message;
  EXPECT_NE(r.message.find("chunk's size"), std::string::npos) << r.message;

  const std::string text = dir_.file("not_a.bag");
  std::ofstream(text) << "this is not a bag\n";
  r = replay(optionsFor(text));
  EXPECT_EQ(r.error, ReplayError::kCorruptBag) << r.message;

  r = replay(optionsFor(dir_.file("nonexistent.bag")));
  EXPECT_EQ(r.error, ReplayError::kMissingFile);
  EXPECT_NE(r.message.find("no such file"), std::string::npos) << r.message;

  ReplayOptions o = optionsFor(bag);
  o.config_files = {dir_.file("nonexistent.yaml")};
  r = replay(o);
  EXPECT_EQ(r.error, ReplayError::kMissingFile) << r.message;
}

TEST_F(ReplayTest, ABagWithoutTheJoyTopicOrWithAWrongTypeIsTheDocumentedError) {
  const std::string bag = dir_.file("nojoy.bag");
  Recording rec;
  rec.duration_s = 2.0;
  rec.joy = false;
  fly(bag, config_, yamlText(tree_), rec);
  Replayed r = replay(optionsFor(bag));
  EXPECT_EQ(r.error, ReplayError::kMissingTopic);
  EXPECT_NE(r.message.find("/joy"), std::string::npos) << r.message;
  EXPECT_NE(r.message.find("--joy-topic"), std::string::npos) << r.message;

  const std::string wrong = dir_.file("wrong.bag");
  {
    rosbag::Bag b(wrong, rosbag::bagmode::Write);
    b.write("/joy", ros::Time(1000), sensor_msgs::Joy());
    b.write("/pose", ros::Time(1000), geometry_msgs::Twist());
  }
  r = replay(optionsFor(wrong));
  EXPECT_EQ(r.error, ReplayError::kWrongType);
  EXPECT_NE(r.message.find("geometry_msgs/Twist"), std::string::npos) << r.message;
}

TEST_F(ReplayTest, ABagWithoutStatusNeedsAConfigAndHasNothingToCompare) {
  const std::string bag = dir_.file("inputs_only.bag");
  Recording rec;
  rec.duration_s = 8.0;
  rec.status = false;
  rec.config = false;
  fly(bag, config_, yamlText(tree_), rec);
  Replayed r = replay(optionsFor(bag));
  EXPECT_EQ(r.error, ReplayError::kBadConfig);
  EXPECT_NE(r.message.find("--config"), std::string::npos) << r.message;

  ReplayOptions o = optionsFor(bag);
  o.config_files = boxFiles();
  r = replay(o);
  ASSERT_EQ(r.error, ReplayError::kNone) << r.message;
  EXPECT_FALSE(r.report.comparison.has_recording);
  EXPECT_EQ(r.report.comparison.message, "no recorded commands to compare");
  EXPECT_GT(r.rows.size(), 700u);
  EXPECT_GT(r.report.summary.armed_ticks, 300) << "the synthesised ticks fly the pilot too";
  const std::size_t rows = r.rows.size();

  // One pose stamped a million seconds later (a corrupt bag time): the silence before it is not
  // synthesised tick by tick, and says so.
  {
    rosbag::Bag b(bag, rosbag::bagmode::Append);
    geometry_msgs::PoseStamped late;
    late.header.stamp = ros::Time(1.0e6 + 1000.0);
    late.pose.orientation.w = 1.0;
    b.write("/pose", late.header.stamp, late);
  }
  r = replay(o);
  ASSERT_EQ(r.error, ReplayError::kNone) << r.message;
  EXPECT_LT(r.rows.size(), rows + 70 * 100u) << "at most the silence's first minute, at 100 Hz";
  bool said = false;
  for (const std::string& note : r.report.notes)
    said |= note.find("not synthesised") != std::string::npos;
  EXPECT_TRUE(said);
}

/// Little-endian ROS 1 serialisation of hand-made messages (another version's definition).
class WireWriter {
 public:
  template <typename T>
  void put(T value) {
    const auto* p = reinterpret_cast<const std::uint8_t*>(&value);
    bytes_.insert(bytes_.end(), p, p + sizeof(T));  // x86: little endian, as ROS writes
  }
  void text(const std::string& s) {
    put(static_cast<std::uint32_t>(s.size()));
    bytes_.insert(bytes_.end(), s.begin(), s.end());
  }
  void time(const ros::Time& t) {
    put(t.sec);
    put(t.nsec);
  }
  const std::vector<std::uint8_t>& bytes() const { return bytes_; }

 private:
  std::vector<std::uint8_t> bytes_;
};

/// RectifierStatus as a later version might define it: fields in another order, new ones of
/// every kind (strings, nested variable-size arrays, a fixed array, float32), the constants.
const char kLaterStatusDefinition[] = R"(# What the rectifier did at one tick (a later version).
Header header
string build_id                # new
uint8 MODE_DISARMED=0
uint8 MODE_ARMED=1
string MODE_NOTE=a '#' and an = sign in a constant
uint8 mode
BarrierNote[] barrier_notes    # new, nested, each of variable size
uint32 tick
float64[3] spare               # new, fixed length
geometry_msgs/Point position
geometry_msgs/Vector3 velocity
float64 yaw_rad
float64 tilt_rad
uint32 poses_fused
uint32 pose_seq
uint32 joy_received
uint32 joy_received_this_tick
uint32 joy_seq
time joy_receive_stamp
bool estimator_initialized
float64 pose_age_s
float32 battery_v              # new
float64 thrust_pwm
float64 roll_rad
float64 pitch_rad
float64 yaw_rate_radps
float64 expertise_roll_rad2
float64 expertise_pitch_rad2
float64 expertise_thrust_n2
float64 expertise_acceleration_m2ps4
float64 expertise_duration_s
bool link_checked
int32 link_cmd_subscribers
bool link_message_required
float64 link_message_age_s
================================================================================
MSG: std_msgs/Header
uint32 seq
time stamp
string frame_id
================================================================================
MSG: cbf_teleop/BarrierNote
string name
float64[] samples
bool active
================================================================================
MSG: geometry_msgs/Point
float64 x
float64 y
float64 z
================================================================================
MSG: geometry_msgs/Vector3
float64 x
float64 y
float64 z
)";

/// The later definition without the fields whose names start with one of `omit`.
std::string definitionWithout(const std::vector<std::string>& omit) {
  std::istringstream in(kLaterStatusDefinition);
  std::string out, line;
  bool root = true;
  while (std::getline(in, line)) {
    if (line.rfind("====", 0) == 0) root = false;
    const std::size_t space = line.find(' ');
    bool dropped = false;
    for (const std::string& o : omit) {
      dropped |= root && space != std::string::npos && line.compare(space + 1, o.size(), o) == 0;
    }
    if (!dropped) out += line + "\n";
  }
  return out;
}

/// Writes `s` as the later version defines it, without the fields whose names start with one
/// of `omit` (their definition: definitionWithout()).
void writeLaterStatusWithout(rosbag::Bag* bag, const std::string& topic, const ros::Time& t,
                             const cbf_teleop::RectifierStatus& s,
                             const std::vector<std::string>& omit) {
  WireWriter w;
  auto has = [&omit](const std::string& name) {
    for (const std::string& o : omit) {
      if (name.rfind(o, 0) == 0) return false;
    }
    return true;
  };
  w.put(s.header.seq);
  w.time(s.header.stamp);
  w.text(s.header.frame_id);
  w.text("build 7");
  w.put(s.mode);
  w.put(static_cast<std::uint32_t>(2));  // barrier_notes
  for (int i = 0; i < 2; ++i) {
    w.text(i == 0 ? "box/x_max" : "box/floor");
    w.put(static_cast<std::uint32_t>(i + 1));
    for (int k = 0; k <= i; ++k) w.put(0.5 * k);
    w.put(static_cast<std::uint8_t>(i));
  }
  if (has("tick")) w.put(s.tick);
  for (int i = 0; i < 3; ++i) w.put(-1.0);
  w.put(s.position.x);
  w.put(s.position.y);
  w.put(s.position.z);
  w.put(s.velocity.x);
  w.put(s.velocity.y);
  w.put(s.velocity.z);
  w.put(s.yaw_rad);
  w.put(s.tilt_rad);
  w.put(s.poses_fused);
  w.put(s.pose_seq);
  w.put(s.joy_received);
  w.put(s.joy_received_this_tick);
  w.put(s.joy_seq);
  w.time(s.joy_receive_stamp);
  w.put(static_cast<std::uint8_t>(s.estimator_initialized));
  w.put(s.pose_age_s);
  w.put(3.7f);
  w.put(s.thrust_pwm);
  w.put(s.roll_rad);
  w.put(s.pitch_rad);
  w.put(s.yaw_rate_radps);
  if (has("expertise_")) {
    w.put(s.expertise_roll_rad2);
    w.put(s.expertise_pitch_rad2);
    w.put(s.expertise_thrust_n2);
    w.put(s.expertise_acceleration_m2ps4);
    w.put(s.expertise_duration_s);
  }
  if (has("link_")) {
    w.put(static_cast<std::uint8_t>(s.link_checked));
    w.put(s.link_cmd_subscribers);
    w.put(static_cast<std::uint8_t>(s.link_message_required));
    w.put(s.link_message_age_s);
  }
  topic_tools::ShapeShifter shifter;
  shifter.morph("0123456789abcdef0123456789abcdef", "cbf_teleop/RectifierStatus",
                definitionWithout(omit), "0");
  std::vector<std::uint8_t> bytes = w.bytes();
  ros::serialization::IStream in(bytes.data(), static_cast<std::uint32_t>(bytes.size()));
  shifter.read(in);
  bag->write(topic, t, shifter);
}

void writeLaterStatus(rosbag::Bag* bag, const std::string& topic, const ros::Time& t,
                      const cbf_teleop::RectifierStatus& s) {
  writeLaterStatusWithout(bag, topic, t, s, {});
}

TEST_F(ReplayTest, AStatusOfAnotherVersionIsReadByFieldName) {
  // One flight, recorded with this build's RectifierStatus and with a later version's: the
  // replay reads both alike and reproduces both bit for bit.
  Recording rec;
  rec.duration_s = 6.0;
  const std::string current = dir_.file("current.bag");
  const Flight flight = fly(current, config_, yamlText(tree_), rec);
  rec.write_status = writeLaterStatus;
  const std::string later = dir_.file("later.bag");
  fly(later, config_, yamlText(tree_), rec);

  const Replayed a = replay(optionsFor(current));
  const Replayed b = replay(optionsFor(later));
  ASSERT_EQ(a.error, ReplayError::kNone) << a.message;
  ASSERT_EQ(b.error, ReplayError::kNone) << b.message;
  EXPECT_TRUE(b.report.comparison.matched()) << firstMismatch(b.report.comparison);
  EXPECT_EQ(b.report.comparison.ticks_compared, static_cast<long>(flight.ticks.size()));
  EXPECT_EQ(b.report.comparison.cmd_vel_matched, a.report.comparison.cmd_vel_matched);
  ASSERT_EQ(a.rows.size(), b.rows.size());
  for (std::size_t i = 0; i < a.rows.size(); ++i) {
    ASSERT_EQ(a.rows[i].tick, b.rows[i].tick);
    ASSERT_EQ(a.rows[i].command.thrust_pwm, b.rows[i].command.thrust_pwm) << i;
    ASSERT_EQ(a.rows[i].command.roll_rad, b.rows[i].command.roll_rad) << i;
  }
  EXPECT_EQ(b.report.comparison.recorded_expertise.acceleration_m2ps4,
            a.report.comparison.recorded_expertise.acceleration_m2ps4);
  bool noted = false;
  for (const std::string& n : b.report.notes) noted |= n.find("read by name") != std::string::npos;
  EXPECT_TRUE(noted) << "the replay says the status is of another version";
}

TEST_F(ReplayTest, AStatusWithoutTheOptionalFieldsReplaysWithoutThemOneWithoutTheTicksIsSkipped) {
  // An older version without the link and expertise fields: replayed, the link taken as not
  // checked (as nodes before the link check did), with a note.
  Recording rec;
  rec.duration_s = 5.0;
  rec.write_status = [](rosbag::Bag* bag, const std::string& topic, const ros::Time& t,
                        const cbf_teleop::RectifierStatus& s) {
    writeLaterStatusWithout(bag, topic, t, s, {"link_", "expertise_"});
  };
  const std::string older = dir_.file("older.bag");
  const Flight flight = fly(older, config_, yamlText(tree_), rec);
  const Replayed r = replay(optionsFor(older));
  ASSERT_EQ(r.error, ReplayError::kNone) << r.message;
  EXPECT_TRUE(r.report.comparison.matched()) << firstMismatch(r.report.comparison);
  EXPECT_EQ(r.report.comparison.ticks_compared, static_cast<long>(flight.ticks.size()));
  int noted = 0;
  for (const std::string& n : r.report.notes) {
    noted += n.find("no link_* fields") != std::string::npos ? 1 : 0;
    noted += n.find("no expertise_* fields") != std::string::npos ? 1 : 0;
  }
  EXPECT_EQ(noted, 2);

  // Without the tick counter a status cannot be tied to its inputs: skipped, with a note, and
  // the bag replays as one without ~status (nothing compared).
  rec.write_status = [](rosbag::Bag* bag, const std::string& topic, const ros::Time& t,
                        const cbf_teleop::RectifierStatus& s) {
    writeLaterStatusWithout(bag, topic, t, s, {"tick"});
  };
  const std::string no_tick = dir_.file("no_tick.bag");
  fly(no_tick, config_, yamlText(tree_), rec);
  const Replayed n = replay(optionsFor(no_tick));
  ASSERT_EQ(n.error, ReplayError::kNone) << n.message;
  EXPECT_FALSE(n.report.comparison.has_recording);
  EXPECT_FALSE(n.report.comparison.has_mismatch);
  bool said = false;
  for (const std::string& note : n.report.notes) {
    said |= note.find("cannot be replayed: it has no tick") != std::string::npos;
  }
  EXPECT_TRUE(said);
  EXPECT_GT(n.rows.size(), 400u) << "the inputs are still replayed";
}

TEST_F(ReplayTest, ABagOfThePreviousReleaseIsReadAndReplayed) {
  // test/data/replay/previous_release.bag: 6 s of sim.launch (box, wall_pusher) recorded with
  // the release that flew the paper's figures, whose RectifierStatus lacks the link, braking
  // and readiness fields of today's and whose configuration lacks keys today's requires
  // (doc/testing.md says how it was recorded).
  const std::string bag = source("test/data/replay/previous_release.bag");

  // Read by field name: every recorded status's command is a cmd_vel the node published.
  ReplayOptions o = optionsFor(bag);
  RecordedBag recorded;
  std::string error;
  ASSERT_EQ(readReplayBag(o, &recorded, &error), ReplayError::kNone) << error;
  EXPECT_TRUE(recorded.status_from_other_version);
  ASSERT_GT(recorded.statuses.size(), 500u);
  std::size_t found = 0, c = 0;
  for (const StatusSample& s : recorded.statuses) {
    const geometry_msgs::Twist twist = toTwist(s.command);
    while (c < recorded.cmds.size() &&
           recorded.cmds[c].bag_time.toSec() < s.bag_time.toSec() - 0.05) {
      ++c;
    }
    for (std::size_t k = c;
         k < recorded.cmds.size() && recorded.cmds[k].bag_time.toSec() < s.bag_time.toSec() + 0.05;
         ++k) {
      const geometry_msgs::Twist& t = recorded.cmds[k].twist;
      if (t.linear.x == twist.linear.x && t.linear.y == twist.linear.y &&
          t.linear.z == twist.linear.z && t.angular.z == twist.angular.z) {
        ++found;
        break;
      }
    }
  }
  EXPECT_GE(found, recorded.statuses.size() - 2) << "decoded commands the node did not publish";
  std::size_t armed = 0;
  for (const StatusSample& s : recorded.statuses) armed += s.mode == 1 ? 1 : 0;
  EXPECT_GT(armed, 300u) << "the recorded flight arms and takes off";

  // Its own configuration names parameters this version reads differently: a clear error.
  Replayed r = replay(o);
  EXPECT_EQ(r.error, ReplayError::kBadConfig);
  EXPECT_NE(r.message.find("another version of cbf_teleop"), std::string::npos) << r.message;

  // With this version's files it replays: the ticks before arming reproduce, and the first
  // difference is a command (this version ramps the thrust after arming; that release did not),
  // never a lost input or tick.
  o.config_files = boxFiles();
  r = replay(o);
  ASSERT_EQ(r.error, ReplayError::kNone) << r.message;
  const ReplayComparison& cmp = r.report.comparison;
  EXPECT_GT(cmp.ticks_compared, 500);
  bool noted = false;
  for (const std::string& n : r.report.notes) noted |= n.find("read by name") != std::string::npos;
  EXPECT_TRUE(noted);
  if (cmp.has_mismatch) {
    EXPECT_TRUE(cmp.first.field.rfind("command.", 0) == 0 || cmp.first.field == "mode")
        << firstMismatch(cmp);
    EXPECT_GT(cmp.first.index, 100) << firstMismatch(cmp);
  }
}

TEST(ReplayOutputTest, CsvRowsHaveTheHeadersColumnsAndFilesAppearOnlyOnCommit) {
  const std::vector<std::string> names = {"box/x_min", "tube/outer"};
  std::ostringstream csv;
  writeReplayCsvHeader(csv, names, true);
  ReplayRow row;
  row.h = {0.1, -0.2};
  row.rectified = true;
  row.result.num_barriers = 2;
  row.result.barriers[1].active = true;
  row.matches = 1;
  writeReplayCsvRow(csv, row, names, true);
  std::istringstream lines(csv.str());
  std::string header, line;
  std::getline(lines, header);
  std::getline(lines, line);
  const auto columns = [](const std::string& s) { return std::count(s.begin(), s.end(), ','); };
  EXPECT_EQ(columns(header), columns(line));
  EXPECT_NE(line.find(",tube/outer,"), std::string::npos) << line;  // the active set

  TempDir dir;
  {
    AtomicFileWriter w(dir.file("a.txt"));
    ASSERT_TRUE(w.open());
    w.stream() << "half";
  }  // no commit: nothing under the real name
  EXPECT_FALSE(std::ifstream(dir.file("a.txt")).good());
  AtomicFileWriter w(dir.file("b.txt"));
  ASSERT_TRUE(w.open());
  w.stream() << "whole\n";
  ASSERT_TRUE(w.commit()) << w.error();
  std::string content;
  std::getline(std::ifstream(dir.file("b.txt")), content);
  EXPECT_EQ(content, "whole");
  AtomicFileWriter bad(dir.file("no/such/dir/c.txt"));
  EXPECT_FALSE(bad.open());
  EXPECT_FALSE(bad.error().empty());
}

}  // namespace
}  // namespace wrapper
}  // namespace cbf_teleop
