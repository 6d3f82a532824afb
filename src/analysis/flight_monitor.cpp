// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
#include "cbf_teleop/analysis/flight_monitor.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace cbf_teleop {
namespace {
constexpr double kAirborneHeight_m = 0.05;
}  // namespace

FlightMonitor::FlightMonitor(const std::vector<NamedBarrier>& barriers) : barriers_(barriers) {
  for (const NamedBarrier& b : barriers_) {
    BarrierRecord r;
    r.name = b.name;
    summary_.barriers.push_back(r);
  }
}

void FlightMonitor::addTruth(double t_s, const Eigen::Vector3d& position_m) {
  if (has_time_ && t_s > t_last_s_ && position_m.z() > kAirborneHeight_m) {
    summary_.airborne_s += t_s - t_last_s_;
  }
  if (!has_time_) {
    has_time_ = true;
    t_first_s_ = t_s;
  }
  t_last_s_ = t_s;
  summary_.duration_s = t_last_s_ - t_first_s_;
  nearest_h_m_ = 1e9;
  for (std::size_t i = 0; i < barriers_.size(); ++i) {
    if (barriers_[i].barrier.shape == BarrierShape::kHorizontalSpeed) continue;
    const double h = evaluateBarrier(barriers_[i].barrier, position_m).h;
    nearest_h_m_ = std::min(nearest_h_m_, h);
    BarrierRecord& r = summary_.barriers[i];
    if (!r.engaged && h >= 0.0) r.engaged = true;
    if (r.engaged && h < r.min_h_m) {
      r.min_h_m = h;
      r.min_h_time_s = t_s;
      if (-h > summary_.deepest_violation_m) {
        summary_.deepest_violation_m = -h;
        summary_.deepest_barrier = r.name;
      }
    }
  }
}

void FlightMonitor::addRectifierStep(bool overridden, bool relaxed, double deviation_mps2,
                                     const Expertise& expertise) {
  ++summary_.steps;
  summary_.overridden_steps += overridden ? 1 : 0;
  const bool significant = deviation_mps2 > kOverrideThreshold_mps2;
  summary_.significant_overrides += significant ? 1 : 0;
  if (std::isfinite(deviation_mps2)) summary_.deviation_sum_mps2 += deviation_mps2;
  std::size_t bin = 0;
  if (nearest_h_m_ >= 0.0) {
    bin = 1;
    while (bin <= kOverrideDistanceEdges_m.size() &&
           nearest_h_m_ >= kOverrideDistanceEdges_m[bin - 1]) {
      ++bin;
    }
  }
  ++summary_.overrides_by_distance[bin].steps;
  summary_.overrides_by_distance[bin].overridden += significant ? 1 : 0;
  summary_.relaxed_steps += relaxed ? 1 : 0;
  summary_.expertise = expertise;
}

void FlightMonitor::setCrash(const std::string& description) {
  if (summary_.crashed) return;
  summary_.crashed = true;
  summary_.crash = description;
}

std::string FlightSummary::format() const {
  std::string out;
  char line[384];
  std::snprintf(line, sizeof(line), "flown %.1f s (%.1f s airborne), %ld rectifier steps\n",
                duration_s, airborne_s, steps);
  out += line;
  out += "closest approach (true position, from when each constraint was first satisfied):\n";
  for (const BarrierRecord& r : barriers) {
    if (r.engaged) {
      std::snprintf(line, sizeof(line), "  %-18s min h %+8.4f m at t = %6.2f s\n", r.name.c_str(),
                    r.min_h_m, r.min_h_time_s);
    } else {
      std::snprintf(line, sizeof(line), "  %-18s never satisfied\n", r.name.c_str());
    }
    out += line;
  }
  std::snprintf(line, sizeof(line), "deepest violation %.4f m%s%s\n", deepest_violation_m,
                deepest_barrier.empty() ? "" : " at ", deepest_barrier.c_str());
  out += line;
  std::snprintf(line, sizeof(line),
                "overridden %.1f %% of steps (%.1f %% by more than %.1f m/s^2, mean |u_hat - u| "
                "%.3f m/s^2), QP relaxed on %ld steps\n"
                "expertise (eq. 21): roll %.3g rad^2, pitch %.3g rad^2, thrust %.3g N^2, "
                "acceleration %.3g (m/s^2)^2\n",
                100.0 * overriddenFraction(), 100.0 * significantOverrideFraction(),
                kOverrideThreshold_mps2, meanDeviation_mps2(), relaxed_steps, expertise.roll_rad2,
                expertise.pitch_rad2, expertise.thrust_n2, expertise.acceleration_m2ps4);
  out += line;
  out += crashed ? "CRASH: " + crash + "\n" : "no crash\n";
  return out;
}

}  // namespace cbf_teleop
