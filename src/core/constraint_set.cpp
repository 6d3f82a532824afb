// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
#include "cbf_teleop/core/constraint_set.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <set>

namespace cbf_teleop {
namespace {

bool finite(const Eigen::Vector3d& v) { return v.allFinite(); }

/// Finite and within ±kMaxRoomExtent_m on every axis (1e308 corners overflow max − min).
template <typename Vector>
bool inRoom(const Vector& v) {
  return v.allFinite() && v.cwiseAbs().maxCoeff() <= kMaxRoomExtent_m;
}
bool inRoom(double v) { return std::isfinite(v) && std::abs(v) <= kMaxRoomExtent_m; }

const std::string kRoomRule = "finite and within +-100 m (kMaxRoomExtent_m, a flight room)";

class ErrorList {
 public:
  ErrorList(const std::string& name, std::vector<std::string>* errors)
      : prefix_(name.empty() ? std::string("<unnamed>") : name), errors_(errors) {}
  void check(bool ok, const std::string& field, const std::string& rule) {
    if (!ok) errors_->push_back(prefix_ + "." + field + ": " + rule);
  }

 private:
  std::string prefix_;
  std::vector<std::string>* errors_;
};

void checkName(const std::string& name, std::vector<std::string>* errors) {
  if (name.empty()) errors->push_back("<unnamed>.name: must not be empty");
}

struct SpecValidator {
  std::vector<std::string>* errors;

  void operator()(const BoxSpec& s) const {
    checkName(s.name, errors);
    ErrorList e(s.name, errors);
    e.check(inRoom(s.min_m), "min_m", "must be " + kRoomRule);
    e.check(inRoom(s.max_m), "max_m", "must be " + kRoomRule);
    e.check((s.min_m.array() < s.max_m.array()).all(), "max_m",
            "must be greater than min_m on every axis");
  }
  void operator()(const TubeSpec& s) const {
    checkName(s.name, errors);
    ErrorList e(s.name, errors);
    e.check(inRoom(s.center_xy_m), "center_xy_m", "must be " + kRoomRule);
    e.check(inRoom(s.outer_radius_m) && inRoom(s.z_min_m) && inRoom(s.z_max_m), "outer_radius_m",
            "outer_radius_m, z_min_m and z_max_m must be " + kRoomRule);
    e.check(std::isfinite(s.inner_radius_m) && s.inner_radius_m > 0.0, "inner_radius_m",
            "must be finite and > 0");
    e.check(std::isfinite(s.outer_radius_m) && s.outer_radius_m > s.inner_radius_m,
            "outer_radius_m", "must be finite and greater than inner_radius_m");
    e.check(std::isfinite(s.z_min_m) && std::isfinite(s.z_max_m) && s.z_min_m < s.z_max_m,
            "z_max_m", "must be finite and greater than z_min_m");
  }
  void operator()(const SuperEllipsoidSpec& s) const {
    checkName(s.name, errors);
    ErrorList e(s.name, errors);
    e.check(inRoom(s.center_m), "center_m", "must be " + kRoomRule);
    e.check(inRoom(s.half_extents_m) && (s.half_extents_m.array() > 0.0).all(), "half_extents_m",
            "must be > 0 on every axis and " + kRoomRule);
    e.check(std::isfinite(s.exponent_r) && s.exponent_r >= 2.0 && s.exponent_r <= 16.0,
            "exponent_r", "must be in [2, 16] (the barrier must be twice differentiable)");
    e.check(std::isfinite(s.exponent_n) && s.exponent_n >= 2.0 && s.exponent_n <= 16.0,
            "exponent_n", "must be in [2, 16] (the barrier must be twice differentiable)");
    e.check(inRoom(s.clearance_m) && s.clearance_m >= 0.0, "clearance_m",
            "must be >= 0 and " + kRoomRule);
  }
  void operator()(const HalfSpaceSpec& s) const {
    checkName(s.name, errors);
    ErrorList e(s.name, errors);
    e.check(finite(s.normal) && s.normal.norm() > 1e-9, "normal", "must be finite and non-zero");
    e.check(std::isfinite(s.offset_m) && finite(s.normal) &&
                std::abs(s.offset_m) <= kMaxRoomExtent_m * s.normal.norm(),
            "offset_m", "offset_m / |normal| must be " + kRoomRule);
  }
  void operator()(const SphereSpec& s) const {
    checkName(s.name, errors);
    ErrorList e(s.name, errors);
    e.check(inRoom(s.center_m), "center_m", "must be " + kRoomRule);
    e.check(inRoom(s.radius_m) && s.radius_m > 0.0, "radius_m", "must be > 0 and " + kRoomRule);
  }
  void operator()(const SpeedLimitSpec& s) const {
    checkName(s.name, errors);
    ErrorList e(s.name, errors);
    e.check(std::isfinite(s.max_horizontal_speed_mps) && s.max_horizontal_speed_mps > 0.0 &&
                s.max_horizontal_speed_mps <= kMaxSpeedLimit_mps,
            "max_horizontal_speed_mps", "must be in (0, 20] (kMaxSpeedLimit_mps)");
    e.check(std::isfinite(s.rate_per_s) && s.rate_per_s > 0.0 && s.rate_per_s <= kMaxPole_per_s,
            "rate_per_s", "must be in (0, 200] [1/s] (kMaxPole_per_s)");
  }
};

void checkPoles(const PolePair& p, const std::string& key, std::vector<std::string>* errors) {
  const bool ok = std::isfinite(p.p1_per_s) && std::isfinite(p.p2_per_s) && p.p1_per_s > 0.0 &&
                  p.p2_per_s > 0.0;
  if (!ok) {
    errors->push_back(key + ": both poles must be finite and > 0 [1/s]");
  } else if (std::max(p.p1_per_s, p.p2_per_s) > kMaxPole_per_s) {
    errors->push_back(key + ": both poles must be <= 200 [1/s] (kMaxPole_per_s: " +
                      "kMaxPoleTimesStep at the fastest node.rate_hz, 1000 Hz)");
  }
}

/// Appends barriers for one spec; gains chosen by direction.
struct Expander {
  const PoleConfig& poles;
  std::vector<NamedBarrier>* out;

  void add(const std::string& name, const Barrier& barrier, bool vertical) const {
    const PolePair& p = vertical ? poles.vertical : poles.horizontal;
    out->push_back({name, barrier, gainsFromPoles(p.p1_per_s, p.p2_per_s), vertical});
  }
  void addHalfSpace(const std::string& name, const Eigen::Vector3d& normal, double offset) const {
    const Barrier b = Barrier::halfSpace(normal, offset);
    add(name, b, std::abs(b.normal.z()) > std::sqrt(0.5));
  }

  void operator()(const BoxSpec& s) const {
    static const char* const kAxis[3] = {"x", "y", "z"};
    for (int i = 0; i < 3; ++i) {
      const Eigen::Vector3d e = Eigen::Vector3d::Unit(i);
      addHalfSpace(s.name + "/" + kAxis[i] + "_min", e, s.min_m[i]);
      addHalfSpace(s.name + "/" + kAxis[i] + "_max", -e, -s.max_m[i]);
    }
  }
  void operator()(const TubeSpec& s) const {
    const Eigen::Vector3d c(s.center_xy_m.x(), s.center_xy_m.y(), 0.0);
    add(s.name + "/inner", Barrier::verticalCylinder(c, s.inner_radius_m, true), false);
    add(s.name + "/outer", Barrier::verticalCylinder(c, s.outer_radius_m, false), false);
    addHalfSpace(s.name + "/z_min", Eigen::Vector3d::UnitZ(), s.z_min_m);
    addHalfSpace(s.name + "/z_max", -Eigen::Vector3d::UnitZ(), -s.z_max_m);
  }
  void operator()(const SuperEllipsoidSpec& s) const {
    const Eigen::Vector3d axes = s.half_extents_m.array() + s.clearance_m;
    add(s.name, Barrier::superEllipsoid(s.center_m, axes, s.exponent_r, s.exponent_n), false);
  }
  void operator()(const HalfSpaceSpec& s) const { addHalfSpace(s.name, s.normal, s.offset_m); }
  void operator()(const SphereSpec& s) const {
    add(s.name, Barrier::sphere(s.center_m, s.radius_m, s.keep_out), false);
  }
  void operator()(const SpeedLimitSpec& s) const {
    add(s.name, Barrier::horizontalSpeedLimit(s.max_horizontal_speed_mps, s.rate_per_s), false);
  }
};

}  // namespace

std::vector<std::string> validate(const ConstraintSpec& spec) {
  std::vector<std::string> errors;
  std::visit(SpecValidator{&errors}, spec);
  return errors;
}

std::vector<std::string> buildBarriers(const std::vector<ConstraintSpec>& specs,
                                       const PoleConfig& poles, std::vector<NamedBarrier>* out) {
  std::vector<std::string> errors;
  checkPoles(poles.horizontal, "poles.horizontal_per_s", &errors);
  checkPoles(poles.vertical, "poles.vertical_per_s", &errors);
  if (specs.empty()) errors.push_back("constraints: the list must not be empty");
  for (const ConstraintSpec& spec : specs) {
    const std::vector<std::string> e = validate(spec);
    errors.insert(errors.end(), e.begin(), e.end());
  }
  if (!errors.empty()) return errors;

  std::vector<NamedBarrier> barriers;
  const Expander expander{poles, &barriers};
  for (const ConstraintSpec& spec : specs) std::visit(expander, spec);
  if (static_cast<int>(barriers.size()) > kMaxBarriers) {
    errors.push_back("constraints: they expand to " + std::to_string(barriers.size()) +
                     " scalar barriers; at most " + std::to_string(kMaxBarriers) +
                     " fit the QP (a box counts 6, a tube 4, others 1)");
  }
  std::set<std::string> names;
  for (const NamedBarrier& b : barriers) {
    if (!names.insert(b.name).second) {
      errors.push_back("constraints: the name '" + b.name + "' is used twice");
    }
  }
  if (errors.empty() && out != nullptr) *out = std::move(barriers);
  return errors;
}

double lowestFloor_m(const std::vector<NamedBarrier>& barriers) {
  double floor_m = std::numeric_limits<double>::infinity();
  for (const NamedBarrier& b : barriers) {
    const Barrier& h = b.barrier;
    // Floors: half-spaces n·r ≥ d whose unit normal is within 45° of +z (as vertical poles).
    if (h.shape == BarrierShape::kHalfSpace && h.normal.z() > std::sqrt(0.5)) {
      floor_m = std::min(floor_m, h.offset_m / h.normal.z());
    }
  }
  return floor_m;
}

std::vector<std::string> checkPolesForRate(const PoleConfig& poles, double rate_hz) {
  std::vector<std::string> errors;
  const double max_pole_per_s = kMaxPoleTimesStep * rate_hz;
  const std::pair<const PolePair*, const char*> pairs[] = {
      {&poles.horizontal, "poles.horizontal_per_s"}, {&poles.vertical, "poles.vertical_per_s"}};
  for (const auto& [pair, key] : pairs) {
    if (std::max(pair->p1_per_s, pair->p2_per_s) > max_pole_per_s) {
      char bound[32];
      std::snprintf(bound, sizeof(bound), "%g", max_pole_per_s);
      errors.push_back(std::string(key) + ": both poles must be <= " + bound +
                       " [1/s] (kMaxPoleTimesStep = 0.2 times node.rate_hz)");
    }
  }
  return errors;
}

}  // namespace cbf_teleop
