// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
#pragma once

#include <string>
#include <vector>

namespace cbf_teleop {
namespace wrapper {

/// Writes `text` to `path`, whole or not at all (AtomicFileWriter), replacing what was there (the
/// closed-loop tools' --out and --csv files); every problem as "cannot write <path>" (empty when
/// written).
std::vector<std::string> writeTextFile(const std::string& path, const std::string& text);

}  // namespace wrapper
}  // namespace cbf_teleop
