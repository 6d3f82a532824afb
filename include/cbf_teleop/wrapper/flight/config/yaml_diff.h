// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
#pragma once

#include <yaml-cpp/yaml.h>

#include <cstddef>
#include <string>
#include <vector>

namespace cbf_teleop {
namespace wrapper {

/// One place where two YAML trees differ: the dotted key (a list entry as key[i]) and what each
/// tree has there: a scalar's text, "(none)", "(N entries)" for lists of different lengths, or
/// "(a map)", "(a list)" where the kinds differ.
struct YamlDifference {
  std::string key;
  std::string a;
  std::string b;
};

/// Where `a` and `b` differ, in key order, at most max_differences of them. Scalars whose texts
/// differ but which read as the same number (1 and 1.0) count as equal; a missing and a null
/// value too.
std::vector<YamlDifference> yamlDifferences(const YAML::Node& a, const YAML::Node& b,
                                            std::size_t max_differences);

}  // namespace wrapper
}  // namespace cbf_teleop
