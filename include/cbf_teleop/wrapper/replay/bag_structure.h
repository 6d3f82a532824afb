// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
#pragma once

#include <string>

namespace cbf_teleop {
namespace wrapper {

/// Whether rosbag can read the bag at `path` without trusting a length or a position that the
/// file does not back. Debian's rosbag parses every record header it meets without bounding its
/// fields (ros::Header::parse reads past the end of a header whose field length is corrupt),
/// allocates whatever a record or chunk claims before it finds the file shorter, and reads the
/// records at the positions the file's index names (the file header's index position, each chunk
/// info's chunk position, each index entry's offset into its chunk) as if they were records. So
/// before rosbag opens a bag, every record of it is walked, chunks decompressed (bz2, lz4):
///  * every record fits in the file and every record of a chunk in the chunk, and every field of
///    every record header and connection header fits in its header and holds a '=';
///  * a chunk's uncompressed size is its length (no compression), what it decompresses to
///    (bz2, lz4), and at most 1 GiB; its compression is one rosbag knows;
///  * the file header's index position is the start of a record, each chunk info's chunk
///    position the start of a chunk, and each index entry's offset the start of a message in the
///    chunk it follows; index and chunk-info records are as long as their counts say (rosbag reads
///    them by count, so a longer or shorter one leaves it reading from inside another record).
/// What counts as rosbag format 2.0 is what rosbag reads as 2.0 from the first line (it scans
/// "#ROS%s V%d.%d", so a bag whose magic is corrupt can still open as 2.0); a first line that
/// scans as another version is refused, as is an encrypted bag; one that does not scan is left to
/// rosbag (true, and rosbag says why). True, or false with what does not fit in `why`.
bool bagStructureIsSound(const std::string& path, std::string* why);

}  // namespace wrapper
}  // namespace cbf_teleop
