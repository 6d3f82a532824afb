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
#include <sstream>
#include <string>
#include <vector>

#include "cbf_teleop/core/attitude_map.h"
#include "cbf_teleop/core/state_estimator.h"
#include "cbf_teleop/sim/pilot.h"
#include "cbf_teleop/sim/quadrotor_sim.h"
#include "cbf_teleop/wrapper/flight/atomic_file_writer.h"
#include "cbf_teleop/wrapper/flight/config.h"
#include "cbf_teleop/wrapper/flight/conversions.h"
#include "cbf_teleop/wrapper/replay/bag_replay.h"
#include "cbf_teleop/wrapper/replay/replay_writers.h"

namespace cbf_teleop {
namespace wrapper {
namespace {

std::string source(const std::string& relative) {
  return std::string(CBF_TELEOP_SOURCE_DIR) + "/" + relative;
}

std::vector<std::string> boxFiles() {
  return {source("config/crazyflie2.yaml"), source("config/rectifier.yaml"),
          source("config/joystick/xbox360.yaml"), source("config/scenarios/box.yaml")};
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
    if (estimator_.initialized()) {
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
    if (in.estimator_initialized) {
      s.position.x = in.state.position_m.x();
      s.position.y = in.state.position_m.y();
      s.position.z = in.state.position_m.z();
      s.velocity.x = in.state.velocity_mps.x();
      s.velocity.y = in.state.velocity_mps.y();
      s.velocity.z = in.state.velocity_mps.z();
      s.yaw_rad = in.state.yaw_rad;
      s.tilt_rad = in.state.tilt_rad;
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
  rosbag::Bag bag(bag_path, rosbag::bagmode::Write);

  // Deliveries in order of arrival: (time [µs], action).
  std::multimap<std::int64_t, std::function<void()>> events;
  auto record = [&](std::int64_t us, const std::string& topic, auto msg) {
    if (us < rec.recorder_start_us) return;
    events.emplace(us, [&bag, us, topic, msg]() { bag.write(topic, rosTime(us), msg); });
  };
  const int axes = config.joystick.requiredAxes();
  const int buttons = config.joystick.requiredButtons();
  std::uint32_t pose_seq = 0, joy_seq = 0;
  bool config_written = false;
  const std::int64_t end_us = static_cast<std::int64_t>(rec.duration_s * 1e6);
  for (std::int64_t us = 0; us <= end_us; us += 100) {
    const double t = static_cast<double>(us) * 1e-6;
    sim.stepTo(t);
    MocapSample sample;
    while (sim.popMocap(t, &sample)) {
      geometry_msgs::PoseStamped pose;
      pose.header.seq = pose_seq++;
      pose.header.stamp = ros::Time(1000.0 + sample.delivery_time_s);
      pose.header.frame_id = "world";
      pose.pose.position.x = sample.position_m.x();
      pose.pose.position.y = sample.position_m.y();
      pose.pose.position.z = sample.position_m.z();
      pose.pose.orientation.w = sample.orientation.w();
      pose.pose.orientation.x = sample.orientation.x();
      pose.pose.orientation.y = sample.orientation.y();
      pose.pose.orientation.z = sample.orientation.z();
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
    if (rec.config && !config_written && us >= rec.recorder_start_us) {
      config_written = true;
      std_msgs::String text;
      text.data = config_yaml;
      record(us + 100, "/rectifier_node/config", text);
    }
    while (!events.empty() && events.begin()->first <= us) {
      const auto action = events.begin()->second;
      events.erase(events.begin());
      action();
    }
    if (us == rec.stray_zero_at_us) record(us + 50, "/cmd_vel", geometry_msgs::Twist());
  }
  for (int k = 0; k < rec.exit_zeros; ++k) {
    bag.write("/cmd_vel", rosTime(end_us + 1000 + 10000 * k), geometry_msgs::Twist());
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
