// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
// The check a bag passes before rosbag reads it: sound bags of every compression pass, and each
// position or length that rosbag would trust without bounding it is refused when it is corrupt.
#include "cbf_teleop/wrapper/replay/bag_structure.h"

#include <geometry_msgs/PoseStamped.h>
#include <gtest/gtest.h>
#include <ros/time.h>
#include <rosbag/bag.h>
#include <sensor_msgs/Joy.h>
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

namespace cbf_teleop {
namespace wrapper {
namespace {

std::string tempPath(const std::string& name) {
  return testing::TempDir() + "bag_structure_" + std::to_string(::getpid()) + "_" + name;
}

/// 1 s of poses at 100 Hz and joy at 50 Hz in chunks of about 2 kB: several chunks, each with
/// index records for two connections.
std::string writeBag(const std::string& name, rosbag::compression::CompressionType compression,
                     int messages = 100) {
  const std::string path = tempPath(name);
  rosbag::Bag bag(path, rosbag::bagmode::Write);
  bag.setCompression(compression);
  bag.setChunkThreshold(2048);
  for (int i = 0; i < messages; ++i) {
    const ros::Time t(1000.0 + 0.01 * i);
    geometry_msgs::PoseStamped pose;
    pose.header.stamp = t;
    pose.header.seq = static_cast<std::uint32_t>(i);
    pose.pose.position.z = 0.01 * i;
    pose.pose.orientation.w = 1.0;
    bag.write("/pose", t, pose);
    if (i % 2 == 0) {
      sensor_msgs::Joy joy;
      joy.header.stamp = t;
      joy.axes.assign(8, 0.1f * static_cast<float>(i % 10));
      joy.buttons.assign(11, 0);
      bag.write("/joy", t, joy);
    }
  }
  bag.close();
  return path;
}

std::string readFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

std::string writeFile(const std::string& name, const std::string& bytes) {
  const std::string path = tempPath(name);
  std::ofstream(path, std::ios::binary) << bytes;
  return path;
}

std::uint32_t u32At(const std::string& b, std::size_t at) {
  std::uint32_t v = 0;
  std::memcpy(&v, b.data() + at, 4);
  return v;
}

/// One top-level record of a bag: where its header and data lie, and its op.
struct Record {
  std::size_t header = 0;  ///< First byte of the header.
  std::size_t header_len = 0;
  std::size_t data = 0;  ///< First byte of the data.
  std::size_t data_len = 0;
  int op = -1;
};

/// The top-level records of a sound format-2.0 bag (the test's own reading of the format).
std::vector<Record> records(const std::string& b) {
  std::vector<Record> out;
  std::size_t pos = 13;  // "#ROSBAG V2.0\n"
  while (pos + 8 <= b.size()) {
    Record r;
    r.header_len = u32At(b, pos);
    r.header = pos + 4;
    r.data_len = u32At(b, r.header + r.header_len);
    r.data = r.header + r.header_len + 4;
    const std::size_t op = b.find(std::string("op=", 3), r.header);
    if (op < r.header + r.header_len) r.op = static_cast<unsigned char>(b[op + 3]);
    out.push_back(r);
    pos = r.data + r.data_len;
  }
  return out;
}

/// Offset of `field=` (e.g. "index_pos") inside record r's header, or npos.
std::size_t fieldValue(const std::string& b, const Record& r, const std::string& field) {
  const std::size_t at = b.find(field + "=", r.header);
  if (at == std::string::npos || at >= r.header + r.header_len) return std::string::npos;
  return at + field.size() + 1;
}

const Record& firstWithOp(const std::vector<Record>& rs, int op) {
  for (const Record& r : rs) {
    if (r.op == op) return r;
  }
  ADD_FAILURE() << "no record with op " << op;
  return rs.front();
}

/// bagStructureIsSound() on `bytes`: "" when sound, else why.
std::string check(const std::string& name, const std::string& bytes) {
  std::string why;
  return bagStructureIsSound(writeFile(name, bytes), &why) ? "" : (why.empty() ? "?" : why);
}

TEST(BagStructure, BagsOfEveryCompressionAndAnEmptyOneAreSound) {
  ros::Time::init();
  const std::pair<const char*, rosbag::compression::CompressionType> kinds[] = {
      {"none.bag", rosbag::compression::Uncompressed},
      {"bz2.bag", rosbag::compression::BZ2},
      {"lz4.bag", rosbag::compression::LZ4}};
  for (const auto& kind : kinds) {
    const std::string bytes = readFile(writeBag(kind.first, kind.second));
    int chunks = 0;
    for (const Record& r : records(bytes)) chunks += r.op == 0x05;
    EXPECT_GT(chunks, 2) << kind.first;  // the index checks span chunks
    EXPECT_EQ(check(kind.first, bytes), "") << kind.first;
  }
  EXPECT_EQ(check("empty.bag", readFile(writeBag("empty_src.bag", rosbag::compression::BZ2, 0))),
            "");
}

TEST(BagStructure, APositionTheIndexNamesThatIsNoRecordIsRefused) {
  ros::Time::init();
  const std::string good = readFile(writeBag("positions.bag", rosbag::compression::Uncompressed));
  const std::vector<Record> rs = records(good);

  std::string bad = good;
  const std::size_t index_pos = fieldValue(good, rs.front(), "index_pos");
  ASSERT_NE(index_pos, std::string::npos);
  bad[index_pos] = static_cast<char>(bad[index_pos] + 1);
  EXPECT_NE(check("index_pos.bag", bad).find("index position"), std::string::npos);

  bad = good;
  const std::size_t chunk_pos = fieldValue(good, firstWithOp(rs, 0x06), "chunk_pos");
  ASSERT_NE(chunk_pos, std::string::npos);
  bad[chunk_pos] = static_cast<char>(bad[chunk_pos] + 1);
  EXPECT_NE(check("chunk_pos.bag", bad).find("chunk position"), std::string::npos);

  // The first index entry's offset (after its u32 s and u32 ns) one byte into its message.
  bad = good;
  const Record& index = firstWithOp(rs, 0x04);
  bad[index.data + 8] = static_cast<char>(bad[index.data + 8] + 1);
  EXPECT_NE(check("index_offset.bag", bad).find("index entry"), std::string::npos);
}

TEST(BagStructure, IndexAndChunkInfoRecordsMustBeAsLongAsTheirCounts) {
  ros::Time::init();
  const std::string good = readFile(writeBag("counts.bag", rosbag::compression::Uncompressed));
  const std::vector<Record> rs = records(good);
  for (const int op : {0x04, 0x06}) {
    std::string bad = good;
    const std::size_t count = fieldValue(good, firstWithOp(rs, op), "count");
    ASSERT_NE(count, std::string::npos);
    bad[count] = static_cast<char>(bad[count] + 1);
    EXPECT_NE(check("count.bag", bad).find("as long as its count"), std::string::npos) << op;
  }
}

TEST(BagStructure, ACompressedChunkMustDecompressToItsSize) {
  ros::Time::init();
  const std::pair<const char*, rosbag::compression::CompressionType> kinds[] = {
      {"bz2", rosbag::compression::BZ2}, {"lz4", rosbag::compression::LZ4}};
  for (const auto& kind : kinds) {
    const std::string good = readFile(writeBag(std::string(kind.first) + ".bag", kind.second));
    const std::vector<Record> rs = records(good);
    const Record& chunk = firstWithOp(rs, 0x05);
    // A byte in the middle of the compressed data.
    std::string bad = good;
    bad[chunk.data + chunk.data_len / 2] ^= 0x5a;
    EXPECT_NE(check("flipped.bag", bad), "") << kind.first;
    // The size field claiming one byte more than the data holds.
    bad = good;
    const std::size_t size = fieldValue(good, chunk, "size");
    ASSERT_NE(size, std::string::npos);
    bad[size] = static_cast<char>(bad[size] + 1);
    EXPECT_NE(check("size.bag", bad).find("does not decompress to its size"), std::string::npos)
        << kind.first;
    // A compression rosbag does not know.
    bad = good;
    const std::size_t compression = fieldValue(good, chunk, "compression");
    ASSERT_NE(compression, std::string::npos);
    bad[compression] = 'x';
    EXPECT_NE(check("compression.bag", bad).find("compression"), std::string::npos) << kind.first;
  }
}

TEST(BagStructure, TheFirstLineDecidesTheFormatAsRosbagReadsIt) {
  ros::Time::init();
  const std::string good = readFile(writeBag("magic.bag", rosbag::compression::Uncompressed));
  std::string bad = good;
  bad[4] = '<';  // "#ROS<AG V2.0": rosbag still opens it as format 2.0, so it is walked
  EXPECT_EQ(check("magic_ok.bag", bad), "");
  bad[17] = static_cast<char>(0x7f);  // and its first header field then runs past its header
  EXPECT_NE(check("magic_bad.bag", bad).find("header field"), std::string::npos);

  std::string old = good;
  old.replace(0, 13, "#ROSRECORD V1.2\n");
  EXPECT_NE(check("format_1_2.bag", old).find("rosbag format 1.2"), std::string::npos);
  std::string zero = good;
  zero.replace(0, 13, "#ROSBAG V0.200\n");         // 0 * 100 + 200: rosbag reads it as 2.0
  EXPECT_NE(check("format_0_200.bag", zero), "");  // the records now start two bytes later
  EXPECT_EQ(check("not_a.bag", "this is not a bag\n"), "");  // rosbag refuses it itself
}

}  // namespace
}  // namespace wrapper
}  // namespace cbf_teleop
