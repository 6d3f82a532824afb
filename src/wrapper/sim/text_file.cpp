// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
#include "cbf_teleop/wrapper/sim/text_file.h"

#include "cbf_teleop/wrapper/flight/atomic_file_writer.h"

namespace cbf_teleop {
namespace wrapper {

std::vector<std::string> writeTextFile(const std::string& path, const std::string& text) {
  AtomicFileWriter file(path);
  if (!file.open()) return {"cannot write " + path};
  file.stream() << text;
  if (!file.commit()) return {"cannot write " + path};
  return {};
}

}  // namespace wrapper
}  // namespace cbf_teleop
