// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
#include "cbf_teleop/wrapper/flight/config/training_config.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <utility>

#include "cbf_teleop/analysis/flight_monitor.h"

namespace cbf_teleop {
namespace wrapper {
namespace {

/// The node as text with its maps' keys sorted, so that the order they were written in does not
/// change the digest.
void canonical(const YAML::Node& node, std::string* out) {
  switch (node.Type()) {
    case YAML::NodeType::Map: {
      // Sorted by index: assigning a YAML::Node (as std::sort would) writes through to the
      // node it refers to.
      std::vector<YAML::Node> values;
      std::vector<std::pair<std::string, std::size_t>> keys;
      for (const auto& e : node) {
        keys.emplace_back(e.first.IsScalar() ? e.first.Scalar() : "?", values.size());
        values.push_back(e.second);
      }
      std::sort(keys.begin(), keys.end());
      *out += '{';
      for (const auto& k : keys) {
        *out += k.first + ':';
        canonical(values[k.second], out);
        *out += ',';
      }
      *out += '}';
      break;
    }
    case YAML::NodeType::Sequence:
      *out += '[';
      for (const auto& e : node) {
        canonical(e, out);
        *out += ',';
      }
      *out += ']';
      break;
    case YAML::NodeType::Scalar:
      *out += '"' + node.Scalar() + '"';
      break;
    default:
      *out += '~';
      break;
  }
}

}  // namespace

TrainingConfig readTrainingConfig(YamlReader& top) {
  TrainingConfig c;
  if (!top.has("training")) return c;
  YamlReader t = top.child("training");
  c.log.path = t.text("database");
  c.log_enabled = !c.log.path.empty();
  c.pilot_name = t.text("pilot_name");
  if (c.pilot_name.empty()) t.fail("pilot_name", "must not be empty (\"unknown\" if nobody says)");
  c.vehicle_name = t.text("vehicle_name");
  if (c.vehicle_name.empty()) t.fail("vehicle_name", "must not be empty");
  // What counts as an override is the flight analysis' definition unless a lab sets its own.
  c.round.override_threshold_mps2 = t.number("override_threshold_mps2", kOverrideThreshold_mps2);
  c.round.airborne_above_arming_m = t.number("airborne_above_arming_m");
  c.round.entry_margin_m = t.number("entry_margin_m");
  t.failEach(c.round.validate());
  c.checkpoint_period_s = t.number("checkpoint_period_s");
  if (!(c.checkpoint_period_s >= training::kMinCheckpointPeriod_s &&
        c.checkpoint_period_s <= training::kMaxCheckpointPeriod_s)) {
    t.fail("checkpoint_period_s", "must be in [0.1, 60]");
  }
  YamlReader r = t.child("rumble");
  c.rumble.enabled = r.boolean("enabled");
  c.rumble.full_scale_mps2 = r.number("full_scale_mps2");
  c.rumble.max_rate_hz = r.number("max_rate_hz");
  c.rumble.min_change = r.number("min_change");
  c.rumble.refresh_s = r.number("refresh_s");
  training::RumbleParams checked = c.rumble;
  checked.enabled = true;  // a file that only switches it on later must be valid already
  r.failEach(checked.validate());
  if (!(c.rumble.full_scale_mps2 > c.round.override_threshold_mps2)) {
    r.fail("full_scale_mps2", "must be above training.override_threshold_mps2");
  }
  r.rejectUnknownKeys();
  t.rejectUnknownKeys();
  return c;
}

std::string configDigest(const std::string& yaml_text) {
  YAML::Node root;
  try {
    root = YAML::Load(yaml_text);
  } catch (const YAML::Exception&) {
    return "";
  }
  if (root.IsMap()) root.remove("training");
  std::string text;
  canonical(root, &text);
  std::uint64_t h = 1469598103934665603ull;  // FNV-1a, 64 bit
  for (unsigned char ch : text) {
    h ^= ch;
    h *= 1099511628211ull;
  }
  char hex[17];
  std::snprintf(hex, sizeof(hex), "%016llx", static_cast<unsigned long long>(h));
  return hex;
}

training::SessionInfo trainingSession(const TrainingConfig& training, const std::string& scenario,
                                      const std::vector<NamedBarrier>& barriers,
                                      const std::string& config_yaml, const std::string& source) {
  training::SessionInfo info;
  info.pilot = training.pilot_name;
  info.vehicle = training.vehicle_name;
  info.scenario = scenario;
  info.config_digest = configDigest(config_yaml);
  info.config_yaml = config_yaml;
  info.source = source;
  info.round = training.round;
  training::describeConstraints(barriers, &info);
  return info;
}

}  // namespace wrapper
}  // namespace cbf_teleop
