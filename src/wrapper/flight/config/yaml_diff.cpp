// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
#include "cbf_teleop/wrapper/flight/config/yaml_diff.h"

#include <map>

namespace cbf_teleop {
namespace wrapper {
namespace {

bool absent(const YAML::Node& n) { return !n.IsDefined() || n.IsNull(); }

std::string kind(const YAML::Node& n) {
  if (absent(n)) return "(none)";
  if (n.IsMap()) return "(a map)";
  if (n.IsSequence()) return "(a list)";
  return n.Scalar();
}

void collect(const YAML::Node& a, const YAML::Node& b, const std::string& path, std::size_t max,
             std::vector<YamlDifference>* out) {
  if (out->size() >= max || (absent(a) && absent(b))) return;
  const std::string where = path.empty() ? "(root)" : path;
  if (a.IsDefined() && b.IsDefined() && a.IsMap() && b.IsMap()) {
    std::map<std::string, bool> keys;
    // A map or list as a key (as<std::string>() would throw) compares as one placeholder.
    for (const auto& e : a) keys[e.first.IsScalar() ? e.first.Scalar() : "(non-scalar key)"] = true;
    for (const auto& e : b) keys[e.first.IsScalar() ? e.first.Scalar() : "(non-scalar key)"] = true;
    for (const auto& k : keys) {
      collect(a[k.first], b[k.first], path.empty() ? k.first : path + "." + k.first, max, out);
    }
    return;
  }
  if (a.IsDefined() && b.IsDefined() && a.IsSequence() && b.IsSequence()) {
    if (a.size() != b.size()) {
      out->push_back({where, "(" + std::to_string(a.size()) + " entries)",
                      "(" + std::to_string(b.size()) + " entries)"});
      return;
    }
    for (std::size_t i = 0; i < a.size(); ++i) {
      collect(a[i], b[i], path + "[" + std::to_string(i) + "]", max, out);
    }
    return;
  }
  if (!absent(a) && !absent(b) && a.IsScalar() && b.IsScalar()) {
    if (a.Scalar() == b.Scalar()) return;
    double da = 0.0, db = 0.0;
    if (YAML::convert<double>::decode(a, da) && YAML::convert<double>::decode(b, db) && da == db) {
      return;
    }
  }
  out->push_back({where, kind(a), kind(b)});
}

}  // namespace

std::vector<YamlDifference> yamlDifferences(const YAML::Node& a, const YAML::Node& b,
                                            std::size_t max_differences) {
  std::vector<YamlDifference> out;
  collect(a, b, "", max_differences, &out);
  return out;
}

}  // namespace wrapper
}  // namespace cbf_teleop
