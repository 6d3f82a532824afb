// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
#include "cbf_teleop/wrapper/flight/config/launched_parameters.h"

namespace cbf_teleop {
namespace wrapper {
namespace {

// More differences than this are one edit of a whole file; the list says so by its length.
constexpr std::size_t kMaxDifferences = 50;

}  // namespace

LaunchedParameters compareWithLaunched(YAML::Node* tree) {
  LaunchedParameters result;
  if (!tree->IsMap() || !(*tree)[kLaunchedParametersKey].IsDefined()) return result;
  const YAML::Node stored = (*tree)[kLaunchedParametersKey];
  const bool text = stored.IsScalar();
  const std::string stored_text = text ? stored.Scalar() : std::string();
  tree->remove(kLaunchedParametersKey);
  result.respawned = true;
  YAML::Node launched;
  try {
    if (text) launched = YAML::Load(stored_text);
  } catch (const YAML::Exception&) {
    launched = YAML::Node();
  }
  if (!launched.IsMap()) {
    result.changed.push_back({kLaunchedParametersKey, "(unreadable)", "(not compared)"});
    return result;
  }
  result.changed = yamlDifferences(launched, *tree, kMaxDifferences);
  return result;
}

std::string describe(const YamlDifference& d) {
  return d.key + ": as launched " + d.a + ", now " + d.b;
}

}  // namespace wrapper
}  // namespace cbf_teleop
