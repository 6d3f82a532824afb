// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
#pragma once

#include <iosfwd>
#include <string>
#include <vector>

#include "cbf_teleop/analysis/flight_analysis.h"
#include "cbf_teleop/wrapper/replay/replay_types.h"

// What the offline replay writes: the CSV of its rows, the YAML summary and the text report for
// people (rectifier_replay puts them on disk with AtomicFileWriter).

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

}  // namespace wrapper
}  // namespace cbf_teleop
