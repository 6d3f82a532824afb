// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
#include "cbf_teleop/analysis/flight_monitor.h"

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
  for (std::size_t i = 0; i < barriers_.size(); ++i) {
    if (barriers_[i].barrier.shape == BarrierShape::kHorizontalSpeed) continue;
    const double h = evaluateBarrier(barriers_[i].barrier, position_m).h;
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

void FlightMonitor::addRectifierStep(bool overridden, bool relaxed, const Expertise& expertise) {
  ++summary_.steps;
  summary_.overridden_steps += overridden ? 1 : 0;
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
  char line[256];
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
                "overridden %.1f %% of steps, QP relaxed on %ld steps\n"
                "expertise (eq. 21): roll %.3g rad^2, pitch %.3g rad^2, thrust %.3g N^2, "
                "acceleration %.3g (m/s^2)^2\n",
                100.0 * overriddenFraction(), relaxed_steps, expertise.roll_rad2,
                expertise.pitch_rad2, expertise.thrust_n2, expertise.acceleration_m2ps4);
  out += line;
  out += crashed ? "CRASH: " + crash + "\n" : "no crash\n";
  return out;
}

}  // namespace cbf_teleop
