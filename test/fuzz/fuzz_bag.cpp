// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
// libFuzzer target: the offline replay's bag reader (BagReplay::load() and run(), what
// rectifier_replay does) on corrupt bags. At start-up the target records a small valid bag of a
// short flight (the configuration on ~config, joy at 50 Hz, poses at 100 Hz, ~status at 100 Hz),
// three times: with its chunks uncompressed, bz2 and lz4. An input is then either
//  * a whole bag (it starts with "#ROSBAG"), replayed as it is; or
//  * a list of edits of a valid bag: a u32 (little endian) whose top two bits pick the bag (0 and
//    3 uncompressed, 1 bz2, 2 lz4) and whose other bits are a length to cut it to (0 = no cut),
//    then 5-byte records (u32 offset, u8 value XOR-ed into the byte at offset % size),
// so that the mutations stay close to a real recording and reach past the bag's header checks.
// The replay must return an error or a report, never crash, hang or throw.
//
// rosbag::Bag's constructor loads its encryptor plugin through pluginlib (class_loader, which
// dlopen()s librosbag_default_encryption_plugins and with it libgpgme and libcrypto), and its
// destructor unloads it again when no other Bag holds it: a harness that opens one bag per input
// re-ran those libraries' initialisation every time (about a hundred atexit registrations per
// input, and under ASan about 1.4 MB of memory that dlclose() does not give back). One Bag held
// for the process's lifetime keeps the plugin loaded, so every input is read alike.
#include <geometry_msgs/PoseStamped.h>
#include <ros/time.h>
#include <rosbag/bag.h>
#include <sensor_msgs/Joy.h>
#include <std_msgs/String.h>
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "cbf_teleop/RectifierStatus.h"
#include "cbf_teleop/wrapper/flight/config/yaml_files.h"
#include "cbf_teleop/wrapper/replay/bag_replay.h"

namespace {

/// The valid bag, uncompressed, bz2 and lz4.
std::vector<char> g_valid_bags[3];
std::string g_bag_path;

std::string goodConfigYaml() {
  YAML::Node merged;
  const std::vector<std::string> errors =
      cbf_teleop::wrapper::mergeYamlFiles(std::string(CBF_TELEOP_SOURCE_DIR) + "/config",
                                          cbf_teleop::wrapper::rectifierNodeFiles("box"), &merged);
  if (!errors.empty()) {
    std::fprintf(stderr, "fuzz_bag: %s\n", errors.front().c_str());
    std::abort();
  }
  YAML::Emitter out;
  out << merged;
  return out.c_str();
}

/// 0.2 s of a vehicle standing on the floor with the sticks centred, as the node would have
/// recorded it (counts and sequence numbers consistent).
void writeValidBag(const std::string& path, rosbag::compression::CompressionType compression) {
  rosbag::Bag bag(path, rosbag::bagmode::Write);
  bag.setCompression(compression);
  const ros::Time t0(1000.0);
  std_msgs::String config;
  config.data = goodConfigYaml();
  bag.write("/rectifier_node/config", t0, config);
  std::uint32_t pose_seq = 0, joy_seq = 0, joy_received = 0, joy_this_tick = 0;
  for (int ms = 0; ms <= 200; ms += 5) {
    const ros::Time t = t0 + ros::Duration(ms * 1e-3);
    if (ms % 10 == 0) {
      geometry_msgs::PoseStamped pose;
      pose.header.seq = pose_seq++;
      pose.header.stamp = t;
      pose.header.frame_id = "world";
      pose.pose.position.z = 0.02;
      pose.pose.orientation.w = 1.0;
      bag.write("/pose", t, pose);
    }
    if (ms % 20 == 0) {
      sensor_msgs::Joy joy;
      joy.header.seq = joy_seq++;
      joy.header.stamp = t;
      joy.axes.assign(8, 0.0f);
      joy.axes[1] = -1.0f;  // thrust stick down
      joy.buttons.assign(11, 0);
      bag.write("/joy", t, joy);
      ++joy_received;
      ++joy_this_tick;
    }
    if (ms % 10 == 5) {
      cbf_teleop::RectifierStatus s;
      s.header.stamp = t;
      s.tick = static_cast<std::uint32_t>(ms / 10);
      s.mode = cbf_teleop::RectifierStatus::MODE_DISARMED;
      s.mode_name = "DISARMED";
      s.reason = "disarmed";
      s.poses_fused = pose_seq;
      s.pose_seq = pose_seq - 1;
      s.joy_received = joy_received;
      s.joy_received_this_tick = joy_this_tick;
      s.joy_seq = joy_seq - 1;
      joy_this_tick = 0;
      s.qp_status = "optimal";
      bag.write("/rectifier_node/status", t, s);
    }
  }
  bag.close();
}

std::uint32_t le32(const std::uint8_t* p) {
  return static_cast<std::uint32_t>(p[0]) | static_cast<std::uint32_t>(p[1]) << 8 |
         static_cast<std::uint32_t>(p[2]) << 16 | static_cast<std::uint32_t>(p[3]) << 24;
}

}  // namespace

void removeBag() { std::remove(g_bag_path.c_str()); }

extern "C" int LLVMFuzzerInitialize(int* /*argc*/, char*** /*argv*/) {
  ros::Time::init();
  static rosbag::Bag keeps_the_encryptor_plugin_loaded;
  const char* tmp = std::getenv("TMPDIR");
  g_bag_path = std::string(tmp != nullptr ? tmp : "/tmp") + "/cbf_teleop_fuzz_bag." +
               std::to_string(::getpid()) + ".bag";
  std::atexit(removeBag);
  const rosbag::compression::CompressionType kinds[] = {
      rosbag::compression::Uncompressed, rosbag::compression::BZ2, rosbag::compression::LZ4};
  for (int i = 0; i < 3; ++i) {
    writeValidBag(g_bag_path, kinds[i]);
    std::ifstream in(g_bag_path, std::ios::binary);
    g_valid_bags[i].assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  }
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* bytes, std::size_t size) {
  static const char kMagic[] = "#ROSBAG";
  std::vector<char> bag;
  if (size >= sizeof(kMagic) - 1 && std::memcmp(bytes, kMagic, sizeof(kMagic) - 1) == 0) {
    bag.assign(bytes, bytes + size);
  } else {
    const std::uint32_t head = size >= 4 ? le32(bytes) : 0;
    const int kKindOf[] = {0, 1, 2, 0};
    bag = g_valid_bags[kKindOf[head >> 30]];
    if (size >= 4) {
      const std::uint32_t cut = head & 0x3fffffffu;
      if (cut != 0) bag.resize(cut % (bag.size() + 1));
      for (std::size_t at = 4; at + 5 <= size && !bag.empty(); at += 5) {
        bag[le32(bytes + at) % bag.size()] ^= static_cast<char>(bytes[at + 4]);
      }
    }
  }
  {
    std::ofstream out(g_bag_path, std::ios::binary | std::ios::trunc);
    out.write(bag.data(), static_cast<std::streamsize>(bag.size()));
  }
  cbf_teleop::wrapper::ReplayOptions options;
  options.bag_path = g_bag_path;
  cbf_teleop::wrapper::BagReplay replay(options);
  if (replay.load() == cbf_teleop::wrapper::ReplayError::kNone) replay.run(nullptr);
  return 0;
}
