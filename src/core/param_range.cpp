// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
#include "cbf_teleop/core/param_range.h"

#include <cmath>
#include <cstdio>

namespace cbf_teleop {
namespace {

ParamRange makeRange(double lo, double hi, bool lo_open, bool hi_open) {
  ParamRange r;
  r.lo = lo;
  r.hi = hi;
  r.lo_open = lo_open;
  r.hi_open = hi_open;
  return r;
}

}  // namespace

bool ParamRange::contains(double value) const {
  if (!std::isfinite(value)) return false;
  return (lo_open ? value > lo : value >= lo) && (hi_open ? value < hi : value <= hi);
}

std::string ParamRange::rule() const {
  const bool has_lo = std::isfinite(lo), has_hi = std::isfinite(hi);
  const std::string unit = shown_unit.empty() ? "" : " " + shown_unit;
  auto bound = [&](double v) { return formatBound(v * shown_scale) + (v == 0.0 ? "" : unit); };
  if (has_lo && has_hi) {
    return std::string("must be in ") + (lo_open ? "(" : "[") + bound(lo) + ", " + bound(hi) +
           (hi_open ? ")" : "]");
  }
  if (has_lo) return (lo_open ? "must be above " : "must be at least ") + bound(lo);
  if (has_hi) return (hi_open ? "must be below " : "must be at most ") + bound(hi);
  return "must be a finite number";
}

ParamRange ParamRange::shownIn(double scale, const std::string& unit) const {
  ParamRange r = *this;
  r.shown_scale = scale;
  r.shown_unit = unit;
  return r;
}

ParamRange closedRange(double lo, double hi) { return makeRange(lo, hi, false, false); }
ParamRange openClosedRange(double lo, double hi) { return makeRange(lo, hi, true, false); }
ParamRange closedOpenRange(double lo, double hi) { return makeRange(lo, hi, false, true); }
ParamRange openRange(double lo, double hi) { return makeRange(lo, hi, true, true); }
ParamRange atLeast(double lo) { return makeRange(lo, ParamRange().hi, false, false); }
ParamRange above(double lo) { return makeRange(lo, ParamRange().hi, true, false); }
ParamRange atMost(double hi) { return makeRange(ParamRange().lo, hi, false, false); }
ParamRange below(double hi) { return makeRange(ParamRange().lo, hi, false, true); }

bool checkRange(const std::string& key, double value, const ParamRange& range,
                std::vector<std::string>* errors, const std::string& why) {
  if (range.contains(value)) return true;
  errors->push_back(key + ": " + range.rule() + (why.empty() ? "" : " (" + why + ")"));
  return false;
}

std::string formatBound(double value) {
  char text[32];
  std::snprintf(text, sizeof(text), "%.6g", value);
  std::string s = text;
  const std::string::size_type e = s.find('e');
  if (e == std::string::npos) return s;
  std::string mantissa = s.substr(0, e), exponent = s.substr(e + 1);
  const bool negative = !exponent.empty() && exponent[0] == '-';
  if (!exponent.empty() && (exponent[0] == '+' || exponent[0] == '-')) exponent.erase(0, 1);
  while (exponent.size() > 1 && exponent[0] == '0') exponent.erase(0, 1);
  return mantissa + "e" + (negative ? "-" : "") + exponent;
}

}  // namespace cbf_teleop
