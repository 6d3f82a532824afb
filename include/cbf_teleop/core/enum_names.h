// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
#pragma once

#include <initializer_list>
#include <string>

namespace cbf_teleop {

/// The enumerator of `values` whose toString() is `name`: sets *value and returns true; returns
/// false and leaves *value as it was for a name none of them has, or a null `value`. The parser of
/// an enum read from a file, so the name read is the name toString() writes.
template <typename Enum>
bool parseEnumName(const std::string& name, std::initializer_list<Enum> values, Enum* value) {
  if (value == nullptr) return false;
  for (Enum candidate : values) {
    if (name == toString(candidate)) {
      *value = candidate;
      return true;
    }
  }
  return false;
}

}  // namespace cbf_teleop
