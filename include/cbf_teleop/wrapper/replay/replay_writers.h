// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
#pragma once

#include <iosfwd>
#include <memory>
#include <string>
#include <vector>

#include "cbf_teleop/analysis/flight_analysis.h"
#include "cbf_teleop/wrapper/replay/replay.h"

// What the offline replay writes: the CSV of its rows, the YAML summary, the text report for
// people, and the atomic file writer that puts them on disk.

namespace cbf_teleop {
namespace wrapper {

/// The CSV columns (one line, with newline): tick, stamp_s, t_s, mode, the state, pilot and
/// final commands (rad, rad/s, PWM, N), u and û [m/s²], rectified, overridden, QP status,
/// iterations and relaxation, the active set ("|"-separated names), h_<name> and
/// active_<name> per barrier, truth_x/y/z_m if `truth`, and match (1, 0 or empty).
void writeReplayCsvHeader(std::ostream& out, const std::vector<std::string>& barrier_names,
                          bool truth);
/// One row in the columns of writeReplayCsvHeader() (numbers %.17g, "nan" when undefined).
void writeReplayCsvRow(std::ostream& out, const ReplayRow& row,
                       const std::vector<std::string>& barrier_names, bool truth);

/// The report as YAML (summary, comparison with the first mismatch, performance), for
/// --summary and for scripts/plot_flight.py.
std::string replayReportYaml(const ReplayReport& report, const ReplayOptions& options);
/// A few lines for people: the comparison verdict (and first mismatch), the summary.
std::string formatReplayReport(const ReplayReport& report);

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
