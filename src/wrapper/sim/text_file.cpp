// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
#include "cbf_teleop/wrapper/sim/text_file.h"

#include <fstream>

namespace cbf_teleop {
namespace wrapper {

std::vector<std::string> writeTextFile(const std::string& path, const std::string& text) {
  std::ofstream f(path);
  f << text;
  if (!f) return {"cannot write " + path};
  return {};
}

}  // namespace wrapper
}  // namespace cbf_teleop
