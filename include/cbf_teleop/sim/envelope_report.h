// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
#pragma once

#include <string>
#include <vector>

#include "cbf_teleop/sim/envelope.h"

namespace cbf_teleop {

/// The table for people (fixed-width text): the flights that draw every axis (all, inside and
/// outside the target, by scenario, by pilot, by bin of every axis), the override share of every
/// pilot but the adversaries against the distance to the nearest wall (inside the target), then
/// the one-at-a-time flights by bin of their axis and the envelope edges, for the adversaries and
/// the others.
std::string formatEnvelopeTable(const EnvelopeSpec& spec,
                                const std::vector<EnvelopeFlight>& flights, double exit_m = 0.02);

}  // namespace cbf_teleop
