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
#include <cstdio>
#include <cstring>
#include <fstream>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "cbf_teleop/wrapper/flight/conversions.h"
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

/// What walkHeader() picks out of a record header.
struct RecordFields {
  int op = -1;
  std::string compression;
  bool has_size = false;  ///< A chunk's `size`: its records' bytes once uncompressed.
  std::uint32_t size = 0;
};

/// The fields of one record header (or connection header): each a u32 length, then name=value.
/// False (and `why`) if a length runs past the header or a field has no '='. `fields` (may be
/// null) gets the op, compression and size fields' values when present.
bool walkHeader(const char* data, std::uint32_t size, RecordFields* fields, std::string* why) {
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
    if (fields != nullptr && name == "op" && value.size() == 1) {
      fields->op = static_cast<unsigned char>(value[0]);
    }
    if (fields != nullptr && name == "compression") fields->compression = value;
    if (fields != nullptr && name == "size" && value.size() == 4) {
      fields->has_size = true;
      std::memcpy(&fields->size, value.data(), 4);
    }
    pos += len;
  }
  return true;
}

constexpr int kOpConnection = 0x07;
constexpr int kOpChunk = 0x05;

/// rosbag allocates a chunk's uncompressed size before it decompresses it; more than this is
/// not a recording (rosbag record writes chunks of 768 kB unless told otherwise) [bytes].
constexpr std::uint32_t kMaxChunkBytes = 1u << 30;

/// A chunk whose uncompressed size cannot be right: "" or why.
std::string chunkSizeProblem(const RecordFields& chunk, std::uint32_t data_len) {
  if (!chunk.has_size) return "";  // rosbag reports the missing field
  if (chunk.compression == "none" && chunk.size != data_len) {
    return "an uncompressed chunk's size is not its length";
  }
  if (chunk.size > kMaxChunkBytes) return "a chunk claims more than 1 GiB uncompressed";
  return "";
}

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
    RecordFields fields;
    if (!walkHeader(data + pos, header_len, &fields, why)) return false;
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
    if (fields.op == kOpConnection && !walkHeader(data + pos, data_len, nullptr, why)) {
      return false;
    }
    if (fields.op == kOpChunk) {
      if (in_chunk) {
        *why = "a chunk inside a chunk";
        return false;
      }
      const std::string problem = chunkSizeProblem(fields, data_len);
      if (!problem.empty()) {
        *why = problem;
        return false;
      }
      if (fields.compression == "none" && !walkRecords(data + pos, data_len, true, why)) {
        return false;
      }
    }
    pos += data_len;
  }
  return true;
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

/// Phase 3, one message: its sample appended to `out` (a repeated configuration is kept once).
ReplayError readMessage(const rosbag::MessageInstance& m, const ReplayOptions& options,
                        RecordedStatusTopic* status, RecordedBag* out, std::string* error) {
  const std::string& topic = m.getTopic();
  const ros::Time bag_time = m.getTime();
  if (topic == options.pose_topic) {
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
    if (!status->read(m, out, &problem)) {
      return fail(ReplayError::kCorruptBag,
                  options.bag_path + ": " + topic + " message " +
                      std::to_string(out->statuses.size() + 1) + ": " + problem,
                  error);
    }
  } else if (topic == options.config_topic) {
    const auto msg = m.instantiate<std_msgs::String>();
    if (!msg) return fail(ReplayError::kWrongType, topic + ": not a String", error);
    if (out->configs.empty() || out->configs.back().yaml != msg->data) {
      out->configs.push_back(RecordedConfig{bag_time, msg->data});
    }
  } else if (topic == options.cmd_topic) {
    const auto msg = m.instantiate<geometry_msgs::Twist>();
    if (!msg) return fail(ReplayError::kWrongType, topic + ": not a Twist", error);
    out->cmds.push_back(CmdSample{bag_time, *msg});
  } else if (topic == options.truth_topic) {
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
  RecordedStatusTopic status(options.status_topic);
  long count = 0;  // messages read so far, for the message of a bag unreadable in the middle
  try {
    rosbag::View view(bag, rosbag::TopicQuery(query));
    const double begin = view.getBeginTime().toSec();
    const double span = std::max(1e-9, view.getEndTime().toSec() - begin);
    for (const rosbag::MessageInstance& m : view) {
      ++count;
      const ReplayError e = readMessage(m, options, &status, out, error);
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
  status.finish(out);
  return ReplayError::kNone;
}

/// A bag's first line as rosbag reads it: what fgets() reads into 1024 bytes (up to and with the
/// first '\n'), then sscanf("#ROS%99s V%d.%d") on it, the version being major * 100 + minor.
/// rosbag takes any line that scans, so "#ROS<AG V2.0" and "#ROSBAG V0.200" open as format 2.0
/// too: that number, not the exact magic, decides what is walked.
struct VersionLine {
  std::uint64_t length = 0;  ///< Bytes of the file the line takes.
  bool scans = false;        ///< False: rosbag refuses the line ("Error reading version line").
  int major = 0;
  int minor = 0;
  bool isFormat200() const { return scans && 100LL * major + minor == 200; }
};

VersionLine readVersionLine(std::istream& in) {
  char line[1024] = {};
  VersionLine v;
  char c = 0;
  while (v.length < sizeof(line) - 1 && in.get(c)) {
    line[v.length++] = c;
    if (c == '\n') break;
  }
  in.clear();
  char type_name[100];
  v.scans = std::sscanf(line, "#ROS%99s V%d.%d", type_name, &v.major, &v.minor) == 3;
  return v;
}

}  // namespace

bool bagStructureIsSound(const std::string& path, std::string* why) {
  std::ifstream in(path, std::ios::binary | std::ios::ate);
  if (!in) return true;  // rosbag says why
  const std::uint64_t file_size = static_cast<std::uint64_t>(in.tellg());
  in.seekg(0);
  const VersionLine version = readVersionLine(in);
  if (!version.scans) return true;  // rosbag refuses the line itself
  if (!version.isFormat200()) {
    *why = "rosbag format " + std::to_string(version.major) + "." + std::to_string(version.minor) +
           ", and the replay reads format 2.0 only";
    return false;
  }
  // Top-level records one by one (a bag may be large): headers, connection records and
  // uncompressed chunks are read and walked, other data is skipped.
  std::uint64_t pos = version.length;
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
  // A length that runs past the end of the file is refused before rosbag reads it: rosbag
  // allocates what a record claims (2 GB for a corrupt length) before it finds the file shorter.
  const char* const kCutOff =
      "a record runs past the end of the file (a recording cut off: `rosbag reindex` may "
      "recover it)";
  while (pos < file_size) {
    std::uint32_t header_len = 0, data_len = 0;
    if (!readLength(&header_len) || header_len > file_size - pos || !readBlock(header_len)) {
      *why = kCutOff;
      return false;
    }
    RecordFields fields;
    if (!walkHeader(buffer.data(), header_len, &fields, why)) return false;
    if (!readLength(&data_len) || data_len > file_size - pos) {
      *why = kCutOff;
      return false;
    }
    if (fields.op == kOpChunk) {
      const std::string problem = chunkSizeProblem(fields, data_len);
      if (!problem.empty()) {
        *why = problem;
        return false;
      }
    }
    const bool walk =
        fields.op == kOpConnection || (fields.op == kOpChunk && fields.compression == "none");
    if (!walk) {
      in.seekg(data_len, std::ios::cur);
      pos += data_len;
      continue;
    }
    if (!readBlock(data_len)) {
      *why = kCutOff;
      return false;
    }
    const bool sound = fields.op == kOpConnection
                           ? walkHeader(buffer.data(), data_len, nullptr, why)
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
