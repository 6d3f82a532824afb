// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
// libFuzzer target: the replay's by-name reader of recorded messages (message_definition.h,
// replay_status.h) on any definition text and any message bytes, as a corrupt or hostile bag
// carries them. An input is a u16 (little endian) length n, then n bytes of definition text,
// then the serialised message. Parsing and reading must return true or false, never crash,
// hang, read out of bounds or throw.
#include <ros/time.h>

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "cbf_teleop/wrapper/replay/message_definition.h"
#include "cbf_teleop/wrapper/replay/replay_status.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* bytes, std::size_t size) {
  if (size < 2) return 0;
  const std::size_t n = static_cast<std::size_t>(bytes[0]) | static_cast<std::size_t>(bytes[1])
                                                                 << 8;
  if (n > size - 2) return 0;
  const std::string definition(reinterpret_cast<const char*>(bytes + 2), n);
  const std::uint8_t* message = bytes + 2 + n;
  const std::size_t message_size = size - 2 - n;

  cbf_teleop::wrapper::MessageDefinition parsed;
  std::string why;
  if (parsed.parse("pkg/Root", definition, &why)) {
    static const std::vector<std::string> kPaths = {"a",   "b",     "header.stamp", "header.seq",
                                                    "x.y", "x.y.z", "tick",         "name"};
    cbf_teleop::wrapper::FieldReader reader(parsed, kPaths);
    if (reader.read(message, message_size, &why)) {
      for (std::size_t i = 0; i < kPaths.size(); ++i) {
        double d = 0.0;
        std::uint32_t u = 0, sec = 0, nsec = 0;
        std::int32_t s = 0;
        bool b = false;
        std::string text;
        reader.number(i, &d);
        reader.unsignedInteger(i, &u);
        reader.signedInteger(i, &s);
        reader.boolean(i, &b);
        reader.time(i, &sec, &nsec);
        reader.text(i, &text);
      }
    }
  }
  cbf_teleop::wrapper::RecordedStatusReader status;
  if (status.prepare(definition, &why)) {
    status.missingOptional();
    cbf_teleop::wrapper::StatusSample sample;
    status.decode(message, message_size, ros::Time(1.0), &sample, &why);
  }
  return 0;
}
