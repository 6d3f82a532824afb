// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
#include "cbf_teleop/wrapper/flight/atomic_file_writer.h"

#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <utility>

namespace cbf_teleop {
namespace wrapper {

AtomicFileWriter::AtomicFileWriter(std::string path) : path_(std::move(path)) {
  temp_path_ = path_ + ".tmp." + std::to_string(::getpid());
}

AtomicFileWriter::~AtomicFileWriter() {
  if (!committed_ && file_) {
    file_->close();
    std::remove(temp_path_.c_str());
  }
}

bool AtomicFileWriter::open() {
  file_ = std::make_unique<std::ofstream>(temp_path_, std::ios::out | std::ios::trunc);
  if (!*file_) {
    error_ = path_ + ": cannot be written (" + std::strerror(errno) + ")";
    file_.reset();
    return false;
  }
  return true;
}

std::ostream& AtomicFileWriter::stream() { return *file_; }

bool AtomicFileWriter::commit() {
  if (!file_) return false;
  file_->flush();
  const bool ok = static_cast<bool>(*file_);
  file_->close();
  if (!ok || file_->fail()) {
    error_ = path_ + ": write failed";
    std::remove(temp_path_.c_str());
    file_.reset();
    return false;
  }
  if (std::rename(temp_path_.c_str(), path_.c_str()) != 0) {
    error_ = path_ + ": cannot be written (" + std::strerror(errno) + ")";
    std::remove(temp_path_.c_str());
    file_.reset();
    return false;
  }
  committed_ = true;
  file_.reset();
  return true;
}

}  // namespace wrapper
}  // namespace cbf_teleop
