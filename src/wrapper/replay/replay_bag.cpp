// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
#include "cbf_teleop/wrapper/replay/replay_bag.h"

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

#include <cstdint>
#include <cstring>
#include <fstream>
#include <map>
#include <string>
#include <vector>

#include "cbf_teleop/wrapper/flight/conversions.h"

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

/// The fields of one record header (or connection header): each a u32 length, then name=value.
/// False (and `why`) if a length runs past the header or a field has no '='. `op` and
/// `compression` get those fields' values when present.
bool walkHeader(const char* data, std::uint32_t size, int* op, std::string* compression,
                std::string* why) {
  std::uint32_t pos = 0;
  while (pos < size) {
    std::uint32_t len = 0;
    if (size - pos < 4) {
      *why = "a header field's length is cut off";
      return false;
    }
    std::memcpy(&len, data + pos, 4);
    pos += 4;
    if (len > size - pos) {
      *why = "a header field runs past its header";
      return false;
    }
    const char* field = data + pos;
    const char* eq = static_cast<const char*>(std::memchr(field, '=', len));
    if (eq == nullptr) {
      *why = "a header field has no '='";
      return false;
    }
    const std::string name(field, static_cast<std::size_t>(eq - field));
    const std::string value(eq + 1, static_cast<std::size_t>(field + len - eq - 1));
    if (name == "op" && value.size() == 1 && op != nullptr) {
      *op = static_cast<unsigned char>(value[0]);
    }
    if (name == "compression" && compression != nullptr) *compression = value;
    pos += len;
  }
  return true;
}

constexpr int kOpConnection = 0x07;
constexpr int kOpChunk = 0x05;

/// The records in data[0, size): header length, header, data length, data, one after another.
/// `in_chunk` records may not be chunks themselves.
bool walkRecords(const char* data, std::uint64_t size, bool in_chunk, std::string* why) {
  std::uint64_t pos = 0;
  while (pos < size) {
    std::uint32_t header_len = 0, data_len = 0;
    if (size - pos < 4) {
      *why = "a record's header length is cut off";
      return false;
    }
    std::memcpy(&header_len, data + pos, 4);
    pos += 4;
    if (header_len > size - pos) {
      *why = "a record header runs past its end";
      return false;
    }
    int op = -1;
    std::string compression;
    if (!walkHeader(data + pos, header_len, &op, &compression, why)) return false;
    pos += header_len;
    if (size - pos < 4) {
      *why = "a record's data length is cut off";
      return false;
    }
    std::memcpy(&data_len, data + pos, 4);
    pos += 4;
    if (data_len > size - pos) {
      *why = "a record's data runs past its end";
      return false;
    }
    if (op == kOpConnection && !walkHeader(data + pos, data_len, nullptr, nullptr, why)) {
      return false;
    }
    if (op == kOpChunk) {
      if (in_chunk) {
        *why = "a chunk inside a chunk";
        return false;
      }
      if (compression == "none" && !walkRecords(data + pos, data_len, true, why)) return false;
    }
    pos += data_len;
  }
  return true;
}

}  // namespace

bool bagStructureIsSound(const std::string& path, std::string* why) {
  static const char kMagic[] = "#ROSBAG V2.0\n";
  const std::uint64_t magic_len = sizeof(kMagic) - 1;
  std::ifstream in(path, std::ios::binary | std::ios::ate);
  if (!in) return true;  // rosbag says why
  const std::uint64_t file_size = static_cast<std::uint64_t>(in.tellg());
  in.seekg(0);
  std::string magic(magic_len, '\0');
  if (!in.read(&magic[0], static_cast<std::streamsize>(magic_len)) || magic != kMagic) return true;
  // Top-level records one by one (a bag may be large): headers, connection records and
  // uncompressed chunks are read and walked, other data is skipped.
  std::uint64_t pos = magic_len;
  std::vector<char> buffer;
  auto readLength = [&in, &pos](std::uint32_t* len) {
    if (!in.read(reinterpret_cast<char*>(len), 4)) return false;
    pos += 4;
    return true;
  };
  auto readBlock = [&in, &pos, &buffer](std::uint32_t len) {
    buffer.resize(len);
    if (len > 0 && !in.read(buffer.data(), len)) return false;
    pos += len;
    return true;
  };
  while (pos < file_size) {
    std::uint32_t header_len = 0, data_len = 0;
    // A file that ends inside a record is a cut-off recording: rosbag reports it (and says
    // that `rosbag reindex` may recover it), so the walk stops there.
    if (!readLength(&header_len) || header_len > file_size - pos || !readBlock(header_len)) {
      return true;
    }
    int op = -1;
    std::string compression;
    if (!walkHeader(buffer.data(), header_len, &op, &compression, why)) return false;
    if (!readLength(&data_len) || data_len > file_size - pos) return true;
    const bool walk = op == kOpConnection || (op == kOpChunk && compression == "none");
    if (!walk) {
      in.seekg(data_len, std::ios::cur);
      pos += data_len;
      continue;
    }
    if (!readBlock(data_len)) return true;
    const bool sound = op == kOpConnection
                           ? walkHeader(buffer.data(), data_len, nullptr, nullptr, why)
                           : walkRecords(buffer.data(), data_len, true, why);
    if (!sound) return false;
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
  if (!bagStructureIsSound(options.bag_path, &why)) {
    return fail(ReplayError::kCorruptBag, options.bag_path + ": not a readable bag: " + why);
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

  long count = 0;  // messages read so far, for the message of a bag unreadable in the middle
  try {
    rosbag::View view(bag, rosbag::TopicQuery(query));
    const double begin = view.getBeginTime().toSec();
    const double span = std::max(1e-9, view.getEndTime().toSec() - begin);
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
        s.state.roll_rad = msg->measured_roll_rad;
        s.state.pitch_rad = msg->measured_pitch_rad;
        s.state.attitude_age_s = msg->attitude_age_s;
        s.pose_age_s = msg->pose_age_s;
        s.command =
            CrazyflieCommand{msg->roll_rad, msg->pitch_rad, msg->yaw_rate_radps, msg->thrust_pwm};
        s.expertise.roll_rad2 = msg->expertise_roll_rad2;
        s.expertise.pitch_rad2 = msg->expertise_pitch_rad2;
        s.expertise.thrust_n2 = msg->expertise_thrust_n2;
        s.expertise.acceleration_m2ps4 = msg->expertise_acceleration_m2ps4;
        s.expertise.duration_s = msg->expertise_duration_s;
        s.link.checked = msg->link_checked;
        s.link.cmd_subscribers = msg->link_cmd_subscribers;
        s.link.message_required = msg->link_message_required;
        s.link.message_age_s = msg->link_message_age_s;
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
                                              std::to_string(count) + " messages (" + e.what() +
                                              ")");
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
