// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
#pragma once

#include <ros/message_traits.h>
#include <ros/serialization.h>
#include <rosbag/message_instance.h>

#include <cstdint>
#include <string>
#include <vector>

#include "cbf_teleop/wrapper/replay/message_definition.h"

namespace cbf_teleop {
namespace wrapper {

/// Walks serialised messages of type M with M's own definition (this build's), checking every
/// length against the bytes there are. roscpp sizes an array from the count in the bytes before
/// it checks that the bytes are there, so a corrupt count in a recorded Joy makes it ask for
/// gigabytes: instantiate a message only once its bytes fit.
template <typename M>
class MessageBytesCheck {
 public:
  MessageBytesCheck() : reader_(definition(), {}) {}

  /// Whether message `m`'s bytes fit M, why not in `why` (rosbag's own errors throw, as from
  /// MessageInstance::instantiate()). A message of another type (another md5) is not checked:
  /// instantiate() returns null for it.
  bool fits(const rosbag::MessageInstance& m, std::string* why) {
    const std::string md5 = ros::message_traits::MD5Sum<M>::value();
    if (md5 != "*" && m.getMD5Sum() != "*" && m.getMD5Sum() != md5) return true;
    bytes_.resize(m.size());
    ros::serialization::OStream stream(bytes_.data(), static_cast<std::uint32_t>(bytes_.size()));
    m.write(stream);
    return reader_.read(bytes_.data(), bytes_.size(), why);
  }

  /// M's definition as this build has it; it always parses (the package's tests check).
  static MessageDefinition definition() {
    MessageDefinition d;
    std::string why;
    d.parse(ros::message_traits::DataType<M>::value(), ros::message_traits::Definition<M>::value(),
            &why);
    return d;
  }

  FieldReader reader_;
  std::vector<std::uint8_t> bytes_;
};

}  // namespace wrapper
}  // namespace cbf_teleop
