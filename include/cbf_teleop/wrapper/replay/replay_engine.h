// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
#pragma once

#include <functional>

#include "cbf_teleop/analysis/flight_analysis.h"
#include "cbf_teleop/wrapper/replay/replay_bag.h"
#include "cbf_teleop/wrapper/replay/replay_config.h"
#include "cbf_teleop/wrapper/replay/replay_types.h"

// The replay engine behind BagReplay::run(): rectifier_node's step (the same
// SupervisedRectifier, fed the same inputs at the same times) re-run on a bag's samples, compared
// with the recording bit for bit, and summed up by a FlightAnalyzer. How a tick is replayed is
// documented at BagReplay.

namespace cbf_teleop {
namespace wrapper {

/// Called with every replayed row, in order.
using ReplayRowCallback = std::function<void(const ReplayRow&)>;

/// Replays every recorded ~status tick of `bag` (session by session, with the configuration
/// `configs` gives each), compares each with the recording and checks the recorded cmd_vel.
/// Fills report->summary, comparison, state_source and skipped_ticks and appends to
/// report->notes. Progress from 0.5 to 1. Precondition: bag.statuses is not empty.
void replayRecordedTicks(const ReplayOptions& options, const RecordedBag& bag,
                         const ReplayConfigs& configs, const ReplayRowCallback& on_row,
                         ReplayReport* report);

/// Replays a bag without ~status: ticks synthesised at node.rate_hz from the first pose or joy
/// message, each on the inputs the recorder had received by then (bag time); nothing is
/// compared. Fills report->summary, comparison.message and state_source and appends to
/// report->notes.
void replaySynthesisedTicks(const ReplayOptions& options, const RecordedBag& bag,
                            const ReplayConfigs& configs, const ReplayRowCallback& on_row,
                            ReplayReport* report);

}  // namespace wrapper
}  // namespace cbf_teleop
