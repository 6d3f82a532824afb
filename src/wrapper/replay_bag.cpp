// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
#include "cbf_teleop/wrapper/replay_bag.h"

#include <cbf_teleop/RectifierStatus.h>
#include <geometry_msgs/PoseStamped.h>
#include <nav_msgs/Odometry.h>
#include <ros/message_traits.h>
#include <rosbag/bag.h>
#include <rosbag/exceptions.h>
#include <rosbag/view.h>
#include <sensor_msgs/Joy.h>
#include <std_msgs/String.h>
#include <sys/stat.h>

#include <map>

#include "cbf_teleop/wrapper/conversions.h"

namespace cbf_teleop {
namespace wrapper {
namespace {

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

}  // namespace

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

ReplayError readReplayBag(const ReplayOptions& options, RecordedBag* out, std::string* error) {
  auto fail = [error](ReplayError kind, const std::string& message) {
    *error = message;
    return kind;
  };
  *out = RecordedBag();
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
        out->poses.push_back(p);
      } else if (topic == options.joy_topic) {
        const auto msg = m.instantiate<sensor_msgs::Joy>();
        if (!msg) return fail(ReplayError::kWrongType, topic + ": not a Joy");
        JoySample j;
        j.bag_time = bag_time;
        j.stamp = msg->header.stamp;
        j.seq = msg->header.seq;
        j.axes = msg->axes;
        j.buttons = msg->buttons;
        out->joys.push_back(std::move(j));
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
        out->statuses.push_back(s);
      } else if (topic == options.config_topic) {
        const auto msg = m.instantiate<std_msgs::String>();
        if (!msg) return fail(ReplayError::kWrongType, topic + ": not a String");
        if (out->configs.empty() || out->configs.back().yaml != msg->data) {
          out->configs.push_back(RecordedConfig{bag_time, msg->data});
        }
      } else if (topic == options.cmd_topic) {
        const auto msg = m.instantiate<geometry_msgs::Twist>();
        if (!msg) return fail(ReplayError::kWrongType, topic + ": not a Twist");
        out->cmds.push_back(CmdSample{bag_time, *msg});
      } else if (topic == options.truth_topic) {
        const auto msg = m.instantiate<nav_msgs::Odometry>();
        if (!msg) return fail(ReplayError::kWrongType, topic + ": not an Odometry");
        out->truth.push_back(
            TruthSample{msg->header.stamp.toSec(), toEigen(msg->pose.pose.position)});
      }
      if ((count & 1023) == 0) options.reportProgress(0.5 * (bag_time.toSec() - begin) / span);
    }
    out->messages_read = count;
  } catch (const rosbag::BagException& e) {
    return fail(ReplayError::kCorruptBag, options.bag_path + ": unreadable after " +
                                              std::to_string(out->messages_read) + " messages (" +
                                              e.what() + ")");
  } catch (const ros::Exception& e) {
    return fail(ReplayError::kCorruptBag, options.bag_path + ": unreadable (" + e.what() + ")");
  }
  bag.close();
  std::stable_sort(
      out->truth.begin(), out->truth.end(),
      [](const TruthSample& a, const TruthSample& b) { return a.stamp_s < b.stamp_s; });
  return ReplayError::kNone;
}

}  // namespace wrapper
}  // namespace cbf_teleop
