// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
#pragma once

#include <limits>
#include <string>
#include <vector>

namespace cbf_teleop {

/// An interval a parameter must lie in, each end closed or open, and the rule it stands for in a
/// validate() message: "must be in (0, 1]", "must be at least 0" (no upper end), "must be below
/// 1" (no lower end). An end at ±infinity is no bound; the value itself must be finite (NaN and
/// ±infinity lie in no range).
struct ParamRange {
  double lo = -std::numeric_limits<double>::infinity();
  double hi = std::numeric_limits<double>::infinity();
  bool lo_open = false;
  bool hi_open = false;
  /// The bounds are shown multiplied by this and followed by `shown_unit`, but for a zero
  /// ("(0, 60 deg]", "[-5 deg, 5 deg]" for ranges kept in radians and set in degrees).
  double shown_scale = 1.0;
  std::string shown_unit;

  bool contains(double value) const;
  /// "must be in [lo, hi]" and so on, the numbers as short as they read back ("1e6", "0.15").
  std::string rule() const;
  /// The same range shown in other units: `scale` per unit of the value, `unit` after the bounds.
  ParamRange shownIn(double scale, const std::string& unit) const;
};

/// [lo, hi], (lo, hi], [lo, hi), (lo, hi).
ParamRange closedRange(double lo, double hi);
ParamRange openClosedRange(double lo, double hi);
ParamRange closedOpenRange(double lo, double hi);
ParamRange openRange(double lo, double hi);
/// [lo, ∞), (lo, ∞), (−∞, hi], (−∞, hi).
ParamRange atLeast(double lo);
ParamRange above(double lo);
ParamRange atMost(double hi);
ParamRange below(double hi);

/// Appends "key: <range.rule()>" (then " (why)" when `why` is not empty) to *errors unless
/// range.contains(value). Returns whether the value was in the range.
bool checkRange(const std::string& key, double value, const ParamRange& range,
                std::vector<std::string>* errors, const std::string& why = "");

/// A bound as rule() writes it: at most six significant digits, no "+" or leading zero in an
/// exponent (1e6, 2.5e-5, 0.15, 60000).
std::string formatBound(double value);

}  // namespace cbf_teleop
