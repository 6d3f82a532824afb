// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
#include "cbf_teleop/wrapper/replay/bag_structure.h"

#include <bzlib.h>
#include <roslz4/lz4s.h>

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <memory>
#include <vector>

namespace cbf_teleop {
namespace wrapper {
namespace {

// Record ops of rosbag format 2.0.
constexpr int kOpMessageData = 0x02;
constexpr int kOpFileHeader = 0x03;
constexpr int kOpIndexData = 0x04;
constexpr int kOpChunk = 0x05;
constexpr int kOpChunkInfo = 0x06;
constexpr int kOpConnection = 0x07;

/// The only index-data version of format 2.0: entries of time (u32 s, u32 ns) and offset (u32).
constexpr std::uint32_t kIndexVersion = 1;
constexpr std::uint32_t kIndexEntryBytes = 12;
/// A chunk-info record's data: a (connection, count) pair of u32 per connection.
constexpr std::uint32_t kChunkInfoEntryBytes = 8;

/// rosbag allocates a chunk's uncompressed size before it decompresses it; more than this is
/// not a recording (rosbag record writes chunks of 768 kB unless told otherwise) [bytes].
constexpr std::uint32_t kMaxChunkBytes = 1u << 30;

/// What a record header says that the walk checks. A field is taken only at the size rosbag
/// requires of it (rosbag itself refuses a required field of another size).
struct RecordFields {
  int op = -1;
  std::string compression;
  std::string encryptor;
  bool has_size = false;  ///< A chunk's `size`: its records' bytes once uncompressed.
  std::uint32_t size = 0;
  bool has_count = false;  ///< Entries of an index-data or chunk-info record.
  std::uint32_t count = 0;
  bool has_ver = false;
  std::uint32_t ver = 0;
  bool has_index_pos = false;  ///< The file header's position of the index section.
  std::uint64_t index_pos = 0;
  bool has_chunk_pos = false;  ///< A chunk info's position of its chunk.
  std::uint64_t chunk_pos = 0;
};

template <typename T>
bool takeFixed(const std::string& value, bool* has, T* out) {
  if (value.size() != sizeof(T)) return false;
  std::memcpy(out, value.data(), sizeof(T));
  *has = true;
  return true;
}

void takeField(const std::string& name, const std::string& value, RecordFields* f) {
  if (name == "op" && value.size() == 1) f->op = static_cast<unsigned char>(value[0]);
  if (name == "compression") f->compression = value;
  if (name == "encryptor") f->encryptor = value;
  if (name == "size") takeFixed(value, &f->has_size, &f->size);
  if (name == "count") takeFixed(value, &f->has_count, &f->count);
  if (name == "ver") takeFixed(value, &f->has_ver, &f->ver);
  if (name == "index_pos") takeFixed(value, &f->has_index_pos, &f->index_pos);
  if (name == "chunk_pos") takeFixed(value, &f->has_chunk_pos, &f->chunk_pos);
}

/// Length-prefixed blocks, a u32 length and then that many bytes, one after another in
/// data[0, size): what record headers, their fields and a chunk's records are made of.
class Blocks {
 public:
  Blocks(const char* data, std::uint32_t size) : data_(data), size_(size) {}

  bool more() const { return pos_ < size_; }
  std::uint32_t pos() const { return pos_; }

  /// The next block: false, with `cut_off` (no room for its length) or `runs_past` (longer than
  /// what is left) in why.
  bool next(const char* cut_off, const char* runs_past, const char** block, std::uint32_t* len,
            std::string* why) {
    if (size_ - pos_ < 4) {
      *why = cut_off;
      return false;
    }
    std::memcpy(len, data_ + pos_, 4);
    pos_ += 4;
    if (*len > size_ - pos_) {
      *why = runs_past;
      return false;
    }
    *block = data_ + pos_;
    pos_ += *len;
    return true;
  }

 private:
  const char* data_;
  std::uint32_t size_;
  std::uint32_t pos_ = 0;
};

/// The fields of one record header (or connection header): each a u32 length, then name=value.
/// False (and `why`) if a length runs past the header or a field has no '='. `fields` (may be
/// null) gets what RecordFields keeps.
bool walkHeader(const char* data, std::uint32_t size, RecordFields* fields, std::string* why) {
  Blocks header(data, size);
  while (header.more()) {
    const char* field = nullptr;
    std::uint32_t len = 0;
    if (!header.next("a header field's length is cut off", "a header field runs past its header",
                     &field, &len, why)) {
      return false;
    }
    const char* eq = static_cast<const char*>(std::memchr(field, '=', len));
    if (eq == nullptr) {
      *why = "a header field has no '='";
      return false;
    }
    if (fields != nullptr) {
      takeField(std::string(field, static_cast<std::size_t>(eq - field)),
                std::string(eq + 1, static_cast<std::size_t>(field + len - eq - 1)), fields);
    }
  }
  return true;
}

/// A chunk whose size or compression cannot be right: "" or why.
std::string chunkProblem(const RecordFields& chunk, std::uint32_t data_len) {
  if (!chunk.has_size) return "";  // rosbag reports the missing field
  if (chunk.compression != "none" && chunk.compression != "bz2" && chunk.compression != "lz4") {
    return "a chunk's compression is none of none, bz2 and lz4";
  }
  if (chunk.compression == "none" && chunk.size != data_len) {
    return "an uncompressed chunk's size is not its length";
  }
  if (chunk.size > kMaxChunkBytes) return "a chunk claims more than 1 GiB uncompressed";
  return "";
}

/// The records of one chunk's uncompressed bytes: header length, header, data length, data, one
/// after another, none a chunk. `message_starts` gets the offset of every message-data record.
bool walkChunkRecords(const char* data, std::uint32_t size,
                      std::vector<std::uint32_t>* message_starts, std::string* why) {
  message_starts->clear();
  Blocks records(data, size);
  while (records.more()) {
    const std::uint32_t start = records.pos();
    const char *header = nullptr, *record_data = nullptr;
    std::uint32_t header_len = 0, data_len = 0;
    if (!records.next("a record's header length is cut off", "a record header runs past its end",
                      &header, &header_len, why)) {
      return false;
    }
    RecordFields fields;
    if (!walkHeader(header, header_len, &fields, why)) return false;
    if (!records.next("a record's data length is cut off", "a record's data runs past its end",
                      &record_data, &data_len, why)) {
      return false;
    }
    if (fields.op == kOpChunk) {
      *why = "a chunk inside a chunk";
      return false;
    }
    if (fields.op == kOpConnection && !walkHeader(record_data, data_len, nullptr, why)) {
      return false;
    }
    if (fields.op == kOpMessageData) message_starts->push_back(start);
  }
  return true;
}

/// A bag's first line as rosbag reads it: what fgets() reads into 1024 bytes (up to and with the
/// first '\n'), then sscanf("#ROS%99s V%d.%d") on it, the version being major * 100 + minor.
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

/// One pass over the top-level records of a format-2.0 file, from after its version line.
class BagWalk {
 public:
  BagWalk(std::istream& in, std::uint64_t file_size, std::uint64_t pos)
      : in_(in), file_size_(file_size), pos_(pos) {}

  /// True if every record is sound and every position the index names is one rosbag can read.
  bool run(std::string* why) {
    while (pos_ < file_size_) {
      if (!walkRecord(why)) return false;
    }
    return positionsAreRecords(why);
  }

 private:
  /// A length that runs past the end of the file is refused before rosbag reads it: rosbag
  /// allocates what a record claims (2 GB for a corrupt length) before it finds the file shorter.
  static constexpr const char* kCutOff =
      "a record runs past the end of the file (a recording cut off: `rosbag reindex` may "
      "recover it)";

  bool readLength(std::uint32_t* len) {
    if (!in_.read(reinterpret_cast<char*>(len), 4)) return false;
    pos_ += 4;
    return true;
  }

  bool readBlock(std::uint32_t len, std::vector<char>* block) {
    block->resize(len);
    if (len > 0 && !in_.read(block->data(), len)) return false;
    pos_ += len;
    return true;
  }

  /// The record at pos_: its header, then its data as its op requires.
  bool walkRecord(std::string* why) {
    const std::uint64_t start = pos_;
    std::uint32_t header_len = 0, data_len = 0;
    if (!readLength(&header_len) || header_len > file_size_ - pos_ ||
        !readBlock(header_len, &buffer_)) {
      *why = kCutOff;
      return false;
    }
    RecordFields fields;
    if (!walkHeader(buffer_.data(), header_len, &fields, why)) return false;
    if (!readLength(&data_len) || data_len > file_size_ - pos_) {
      *why = kCutOff;
      return false;
    }
    record_starts_.push_back(start);
    const bool first = record_starts_.size() == 1;
    if (first && fields.op == kOpFileHeader && !takeFileHeader(fields, why)) return false;
    switch (fields.op) {
      case kOpConnection:
        return readData(data_len, why) && walkHeader(buffer_.data(), data_len, nullptr, why);
      case kOpChunk:
        chunk_starts_.push_back(start);
        return walkChunk(fields, data_len, why);
      case kOpIndexData:
        return walkIndex(fields, data_len, why);
      case kOpChunkInfo:
        return walkChunkInfo(fields, data_len, why);
      default:
        in_.seekg(data_len, std::ios::cur);
        pos_ += data_len;
        return true;
    }
  }

  bool readData(std::uint32_t data_len, std::string* why) {
    if (readBlock(data_len, &buffer_)) return true;
    *why = kCutOff;
    return false;
  }

  bool takeFileHeader(const RecordFields& fields, std::string* why) {
    if (!fields.encryptor.empty() && fields.encryptor != "rosbag/NoEncryptor") {
      *why = "an encrypted bag (" + fields.encryptor + "), which the replay does not read";
      return false;
    }
    index_pos_ = fields.has_index_pos ? fields.index_pos : 0;
    return true;
  }

  /// A chunk's records, decompressed when they are; what its index records may point at.
  bool walkChunk(const RecordFields& fields, std::uint32_t data_len, std::string* why) {
    chunk_known_ = false;
    const std::string problem = chunkProblem(fields, data_len);
    if (!problem.empty()) {
      *why = problem;
      return false;
    }
    if (!readData(data_len, why)) return false;
    if (!fields.has_size) return true;  // rosbag refuses it when it reads it
    const char* records = buffer_.data();
    if (fields.compression != "none") {
      if (!decompress(fields, data_len, why)) return false;
      records = uncompressed_.get();
    }
    if (!walkChunkRecords(records, fields.size, &message_starts_, why)) return false;
    chunk_known_ = true;
    return true;
  }

  /// buffer_[0, data_len) decompressed into uncompressed_, exactly `fields.size` bytes.
  bool decompress(const RecordFields& fields, std::uint32_t data_len, std::string* why) {
    // Not zeroed: a corrupt size claims memory that a failing decompression never touches.
    uncompressed_.reset(new char[std::max<std::uint32_t>(fields.size, 1)]);
    unsigned int out_len = fields.size;
    bool ok = false;
    if (fields.compression == "bz2") {
      ok = BZ2_bzBuffToBuffDecompress(uncompressed_.get(), &out_len, buffer_.data(), data_len, 0,
                                      0) == BZ_OK;
    } else {
      ok = roslz4_buffToBuffDecompress(buffer_.data(), data_len, uncompressed_.get(), &out_len) ==
           ROSLZ4_OK;
    }
    if (ok && out_len == fields.size) return true;
    *why = "a " + fields.compression + " chunk does not decompress to its size";
    return false;
  }

  /// An index record: as long as its count says, and (format 2.0's version) every entry's offset
  /// the start of a message in the chunk before it.
  bool walkIndex(const RecordFields& fields, std::uint32_t data_len, std::string* why) {
    if (!readData(data_len, why)) return false;
    if (!fields.has_count || !fields.has_ver || fields.ver != kIndexVersion) return true;
    if (static_cast<std::uint64_t>(fields.count) * kIndexEntryBytes != data_len) {
      *why = "an index record is not as long as its count says";
      return false;
    }
    if (!chunk_known_) {
      *why = "an index record follows no readable chunk";
      return false;
    }
    for (std::uint32_t i = 0; i < fields.count; ++i) {
      std::uint32_t offset = 0;
      std::memcpy(&offset, buffer_.data() + i * kIndexEntryBytes + 8, 4);
      if (!std::binary_search(message_starts_.begin(), message_starts_.end(), offset)) {
        *why = "an index entry points at no message of its chunk";
        return false;
      }
    }
    return true;
  }

  /// A chunk-info record: as long as its count says; its chunk position is checked at the end.
  bool walkChunkInfo(const RecordFields& fields, std::uint32_t data_len, std::string* why) {
    if (fields.has_count &&
        static_cast<std::uint64_t>(fields.count) * kChunkInfoEntryBytes != data_len) {
      *why = "a chunk-info record is not as long as its count says";
      return false;
    }
    if (fields.has_chunk_pos) chunk_positions_.push_back(fields.chunk_pos);
    in_.seekg(data_len, std::ios::cur);
    pos_ += data_len;
    return true;
  }

  /// The positions rosbag seeks to: the index section at a record, every chunk info's at a chunk.
  bool positionsAreRecords(std::string* why) const {
    // Record starts grow with the walk, so both lists are sorted.
    // An index section at the end of the file is empty (a bag without messages).
    if (index_pos_ != 0 && index_pos_ != file_size_ &&
        !std::binary_search(record_starts_.begin(), record_starts_.end(), index_pos_)) {
      *why = "the file header's index position is not a record (`rosbag reindex` may recover it)";
      return false;
    }
    for (const std::uint64_t p : chunk_positions_) {
      if (!std::binary_search(chunk_starts_.begin(), chunk_starts_.end(), p)) {
        *why = "a chunk-info record's chunk position is not a chunk";
        return false;
      }
    }
    return true;
  }

  std::istream& in_;
  const std::uint64_t file_size_;
  std::uint64_t pos_;
  std::vector<char> buffer_;
  std::unique_ptr<char[]> uncompressed_;
  std::vector<std::uint64_t> record_starts_;
  std::vector<std::uint64_t> chunk_starts_;
  std::vector<std::uint64_t> chunk_positions_;
  std::uint64_t index_pos_ = 0;
  bool chunk_known_ = false;  ///< The last chunk was walked: message_starts_ are its messages.
  std::vector<std::uint32_t> message_starts_;
};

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
  return BagWalk(in, file_size, version.length).run(why);
}

}  // namespace wrapper
}  // namespace cbf_teleop
