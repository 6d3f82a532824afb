// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
#pragma once

#include <fstream>
#include <memory>
#include <string>

namespace cbf_teleop {
namespace wrapper {

/// Writes a file by writing `path`.tmp.<pid> and renaming it on commit(), so that a failed run
/// never leaves a half-written file under the real name (the temporary is removed).
class AtomicFileWriter {
 public:
  explicit AtomicFileWriter(std::string path);
  ~AtomicFileWriter();
  AtomicFileWriter(const AtomicFileWriter&) = delete;
  AtomicFileWriter& operator=(const AtomicFileWriter&) = delete;

  /// False (and a message in error()) when the temporary file cannot be created.
  bool open();
  std::ostream& stream();
  /// Flushes, closes and renames; false (temporary removed, error() set) on any failure.
  bool commit();
  const std::string& error() const { return error_; }

 private:
  std::string path_;
  std::string temp_path_;
  std::unique_ptr<std::ofstream> file_;
  bool committed_ = false;
  std::string error_;
};

}  // namespace wrapper
}  // namespace cbf_teleop
