// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
#include "cbf_teleop/wrapper/replay/replay_bag.h"

#include <cbf_teleop/RectifierStatus.h>
#include <geometry_msgs/PoseStamped.h>
#include <nav_msgs/Odometry.h>
#include <ros/message_traits.h>
#include <ros/serialization.h>
#include <rosbag/bag.h>
#include <rosbag/exceptions.h>
#include <rosbag/view.h>
#include <sensor_msgs/Joy.h>
#include <std_msgs/String.h>
#include <sys/stat.h>

#include <cstdint>
#include <cstring>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "cbf_teleop/wrapper/flight/conversions.h"
#include "cbf_teleop/wrapper/replay/bag_structure.h"
#include "cbf_teleop/wrapper/replay/checked_message.h"
#include "cbf_teleop/wrapper/replay/replay_status.h"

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

/// The ~status topic of a bag, each connection's messages decoded by field name with the
/// definition that connection carries (RecordedStatusReader). A connection whose definition
/// cannot be used is skipped, with a note: the replay then has no status from it.
class RecordedStatusTopic {
 public:
  explicit RecordedStatusTopic(const std::string& topic) : topic_(topic) {}

  /// Decodes message `m` into out->statuses (or skips it with its connection). False, with why,
  /// when its bytes do not fit its definition.
  bool read(const rosbag::MessageInstance& m, RecordedBag* out, std::string* why) {
    const boost::shared_ptr<ros::M_string> header = m.getConnectionHeader();
    Connection& c = connections_[header.get()];
    if (!c.prepared) {
      c.prepared = true;
      std::string problem;
      c.usable = c.reader.prepare(m.getMessageDefinition(), &problem);
      if (!c.usable) {
        out->notes.push_back(topic_ + " (" + m.getMD5Sum() + ") cannot be replayed: " + problem +
                             "; its messages are skipped");
      } else {
        for (const std::string& line : c.reader.missingOptional()) {
          if (!noted_missing_) out->notes.push_back(topic_ + ": " + line);
        }
        noted_missing_ = true;
      }
    }
    if (!c.usable) {
      ++c.skipped;
      return true;
    }
    buffer_.resize(m.size());
    ros::serialization::OStream stream(buffer_.data(), static_cast<std::uint32_t>(buffer_.size()));
    m.write(stream);
    StatusSample s;
    if (!c.reader.decode(buffer_.data(), buffer_.size(), m.getTime(), &s, why)) return false;
    out->statuses.push_back(s);
    return true;
  }

  /// After the last message: how many were skipped.
  void finish(RecordedBag* out) const {
    long skipped = 0;
    for (const auto& c : connections_) skipped += c.second.skipped;
    if (skipped > 0) {
      out->notes.push_back(std::to_string(skipped) + " " + topic_ +
                           " message(s) skipped: without them the replay compares nothing");
    }
  }

 private:
  struct Connection {
    bool prepared = false;
    bool usable = false;
    long skipped = 0;
    RecordedStatusReader reader;
  };
  std::string topic_;
  std::map<const ros::M_string*, Connection> connections_;
  std::vector<std::uint8_t> buffer_;
  bool noted_missing_ = false;
};

/// The bag's topics with their types (the first connection of each).
std::map<std::string, TopicInfo> topicsOf(const rosbag::Bag& bag) {
  std::map<std::string, TopicInfo> topics;
  rosbag::View all(bag);
  for (const rosbag::ConnectionInfo* c : all.getConnections()) {
    topics[c->topic] = TopicInfo{c->datatype, c->md5sum};
  }
  return topics;
}

/// `message` into `error`, returning `kind`.
ReplayError fail(ReplayError kind, const std::string& message, std::string* error) {
  *error = message;
  return kind;
}

/// Phase 1: the file is a regular file whose records fit, and rosbag opens it.
ReplayError openBag(const std::string& path, rosbag::Bag* bag, std::string* error) {
  std::string why;
  if (!isRegularFile(path, &why)) return fail(ReplayError::kMissingFile, path + ": " + why, error);
  if (!bagStructureIsSound(path, &why)) {
    return fail(ReplayError::kCorruptBag, path + ": not a readable bag: " + why, error);
  }
  try {
    bag->open(path, rosbag::bagmode::Read);
  } catch (const rosbag::BagUnindexedException&) {
    return fail(ReplayError::kCorruptBag,
                path +
                    ": not a readable bag: it has no index (a recording that was cut off); "
                    "`rosbag reindex` may recover it",
                error);
  } catch (const rosbag::BagException& e) {
    return fail(ReplayError::kCorruptBag,
                path + ": not a readable bag (" + e.what() +
                    "); if the recording was cut off, `rosbag reindex` may recover it",
                error);
  }
  return ReplayError::kNone;
}

/// Phase 2: the topics the replay reads are in the bag (the required ones) with the types it
/// reads; their names go to `query`. The status may be of any version (read by field name):
/// another one is noted in `out`.
ReplayError checkTopics(const ReplayOptions& options, const rosbag::Bag& bag, RecordedBag* out,
                        std::vector<std::string>* query, std::string* error) {
  std::map<std::string, TopicInfo> topics;
  try {
    topics = topicsOf(bag);
  } catch (const rosbag::BagException& e) {
    return fail(ReplayError::kCorruptBag,
                options.bag_path + ": not a readable bag (" + e.what() + ")", error);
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
  for (const Wanted& w : wanted) {
    if (w.name->empty()) {
      if (w.required) {
        return fail(ReplayError::kMissingTopic, std::string(w.option) + " must not be empty",
                    error);
      }
      continue;
    }
    const auto it = topics.find(*w.name);
    if (it == topics.end()) {
      if (w.required) {
        return fail(ReplayError::kMissingTopic,
                    options.bag_path + ": no topic " + *w.name + " (" + w.type.datatype +
                        ") in the bag (it has: " + topicList() + "); name it with " + w.option,
                    error);
      }
      continue;
    }
    const TopicInfo& got = it->second;
    if (got.datatype != w.type.datatype) {
      return fail(ReplayError::kWrongType,
                  options.bag_path + ": topic " + *w.name + " is " + got.datatype + ", expected " +
                      w.type.datatype + " (" + w.option + ")",
                  error);
    }
    // The status is read by field name with the definition it was recorded with (any
    // version); the other topics are stable message types, read as this build's.
    const bool by_name = w.name == &options.status_topic;
    if (!by_name && got.md5sum != w.type.md5sum && got.md5sum != "*") {
      return fail(ReplayError::kWrongType,
                  options.bag_path + ": topic " + *w.name +
                      " was recorded with another definition of " + got.datatype + " (md5 " +
                      got.md5sum + ", this build reads " + w.type.md5sum + ")",
                  error);
    }
    if (by_name && got.md5sum != w.type.md5sum) {
      out->status_from_other_version = true;
      out->notes.push_back(*w.name + " was recorded by another version of cbf_teleop (" +
                           got.datatype + " md5 " + got.md5sum + ", this build's " + w.type.md5sum +
                           "): its fields are read by name");
    }
    query->push_back(*w.name);
  }
  return ReplayError::kNone;
}

/// What reads the messages of each topic: the status by its recorded definition, the others
/// as this build's types once their bytes fit them.
struct TopicReaders {
  explicit TopicReaders(const std::string& status_topic) : status(status_topic) {}
  RecordedStatusTopic status;
  MessageBytesCheck<geometry_msgs::PoseStamped> pose;
  MessageBytesCheck<sensor_msgs::Joy> joy;
  MessageBytesCheck<std_msgs::String> config;
  MessageBytesCheck<geometry_msgs::Twist> cmd;
  MessageBytesCheck<nav_msgs::Odometry> truth;
};

/// Phase 3, one message: its sample appended to `out` (a repeated configuration is kept once).
ReplayError readMessage(const rosbag::MessageInstance& m, const ReplayOptions& options,
                        TopicReaders* readers, RecordedBag* out, std::string* error) {
  const std::string& topic = m.getTopic();
  const ros::Time bag_time = m.getTime();
  std::string why;
  auto corrupt = [&](const char* type) {
    return fail(ReplayError::kCorruptBag,
                options.bag_path + ": a " + type + " on " + topic + " at bag time " +
                    std::to_string(bag_time.toSec()) + " s does not fit its type: " + why,
                error);
  };
  if (topic == options.pose_topic) {
    if (!readers->pose.fits(m, &why)) return corrupt("PoseStamped");
    const auto msg = m.instantiate<geometry_msgs::PoseStamped>();
    if (!msg) return fail(ReplayError::kWrongType, topic + ": not a PoseStamped", error);
    PoseSample p;
    p.bag_time = bag_time;
    p.stamp = msg->header.stamp;
    p.seq = msg->header.seq;
    p.position_m = toEigen(msg->pose.position);
    p.orientation = toEigen(msg->pose.orientation);
    out->poses.push_back(p);
  } else if (topic == options.joy_topic) {
    if (!readers->joy.fits(m, &why)) return corrupt("Joy");
    const auto msg = m.instantiate<sensor_msgs::Joy>();
    if (!msg) return fail(ReplayError::kWrongType, topic + ": not a Joy", error);
    JoySample j;
    j.bag_time = bag_time;
    j.stamp = msg->header.stamp;
    j.seq = msg->header.seq;
    j.axes = msg->axes;
    j.buttons = msg->buttons;
    out->joys.push_back(std::move(j));
  } else if (topic == options.status_topic) {
    std::string problem;
    if (!readers->status.read(m, out, &problem)) {
      return fail(ReplayError::kCorruptBag,
                  options.bag_path + ": " + topic + " message " +
                      std::to_string(out->statuses.size() + 1) + ": " + problem,
                  error);
    }
  } else if (topic == options.config_topic) {
    if (!readers->config.fits(m, &why)) return corrupt("String");
    const auto msg = m.instantiate<std_msgs::String>();
    if (!msg) return fail(ReplayError::kWrongType, topic + ": not a String", error);
    if (out->configs.empty() || out->configs.back().yaml != msg->data) {
      out->configs.push_back(RecordedConfig{bag_time, msg->data});
    }
  } else if (topic == options.cmd_topic) {
    if (!readers->cmd.fits(m, &why)) return corrupt("Twist");
    const auto msg = m.instantiate<geometry_msgs::Twist>();
    if (!msg) return fail(ReplayError::kWrongType, topic + ": not a Twist", error);
    out->cmds.push_back(CmdSample{bag_time, *msg});
  } else if (topic == options.truth_topic) {
    if (!readers->truth.fits(m, &why)) return corrupt("Odometry");
    const auto msg = m.instantiate<nav_msgs::Odometry>();
    if (!msg) return fail(ReplayError::kWrongType, topic + ": not an Odometry", error);
    out->truth.push_back(TruthSample{msg->header.stamp.toSec(), toEigen(msg->pose.pose.position)});
  }
  return ReplayError::kNone;
}

/// Phase 3: every message of the `query` topics, in bag order (progress up to 0.5).
ReplayError readMessages(const ReplayOptions& options, const rosbag::Bag& bag,
                         const std::vector<std::string>& query, RecordedBag* out,
                         std::string* error) {
  TopicReaders readers(options.status_topic);
  long count = 0;  // messages read so far, for the message of a bag unreadable in the middle
  try {
    rosbag::View view(bag, rosbag::TopicQuery(query));
    const double begin = view.getBeginTime().toSec();
    const double span = std::max(1e-9, view.getEndTime().toSec() - begin);
    for (const rosbag::MessageInstance& m : view) {
      ++count;
      const ReplayError e = readMessage(m, options, &readers, out, error);
      if (e != ReplayError::kNone) return e;
      if ((count & 1023) == 0) {
        options.reportProgress(0.5 * (m.getTime().toSec() - begin) / span);
      }
    }
  } catch (const rosbag::BagException& e) {
    return fail(ReplayError::kCorruptBag,
                options.bag_path + ": unreadable after " + std::to_string(count) + " messages (" +
                    e.what() + ")",
                error);
  } catch (const ros::Exception& e) {
    return fail(ReplayError::kCorruptBag, options.bag_path + ": unreadable (" + e.what() + ")",
                error);
  }
  out->messages_read = count;
  readers.status.finish(out);
  return ReplayError::kNone;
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
  *out = RecordedBag();
  rosbag::Bag bag;
  ReplayError e = openBag(options.bag_path, &bag, error);
  if (e != ReplayError::kNone) return e;
  std::vector<std::string> query;
  e = checkTopics(options, bag, out, &query, error);
  if (e != ReplayError::kNone) return e;
  e = readMessages(options, bag, query, out, error);
  if (e != ReplayError::kNone) return e;
  bag.close();
  std::stable_sort(
      out->truth.begin(), out->truth.end(),
      [](const TruthSample& a, const TruthSample& b) { return a.stamp_s < b.stamp_s; });
  return ReplayError::kNone;
}

}  // namespace wrapper
}  // namespace cbf_teleop
