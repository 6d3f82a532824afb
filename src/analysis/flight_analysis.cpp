// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
#include "cbf_teleop/analysis/flight_analysis.h"

#include <cmath>
#include <utility>

#include "cbf_teleop/core/barrier.h"

namespace cbf_teleop {

double barrierValueAt(const Barrier& barrier, const VehicleState& state) {
  if (barrier.shape == BarrierShape::kHorizontalSpeed) {
    return speedLimitRow(barrier, state.velocity_mps).h;
  }
  return evaluateBarrier(barrier, state.position_m).h;
}

FlightAnalyzer::FlightAnalyzer(std::vector<std::string> names,
                               std::vector<NamedBarrier> truth_barriers)
    : truth_barriers_(std::move(truth_barriers)) {
  for (std::string& n : names) {
    ConstraintReport r;
    r.name = std::move(n);
    summary_.constraints.push_back(r);
  }
  if (!truth_barriers_.empty()) {
    truth_monitor_ = std::make_unique<FlightMonitor>(truth_barriers_);
    truth_violation_s_.assign(truth_barriers_.size(), 0.0);
  }
}

void FlightAnalyzer::tally(std::vector<ConstraintReport>* reports, std::size_t i, double h,
                           double t_s) {
  ConstraintReport& r = (*reports)[i];
  if (!std::isfinite(h)) return;
  if (!r.engaged && h >= 0.0) r.engaged = true;
  if (r.engaged && h < r.min_h) {
    r.min_h = h;
    r.min_h_t_s = t_s;
  }
}

void FlightAnalyzer::add(const ReplayRow& row) {
  if (!has_previous_) {
    first_stamp_s_ = row.stamp_s;
  } else {
    // The previous tick's decision holds until this one (zero-order hold).
    const double dt = row.stamp_s - previous_.stamp_s;
    if (dt > 0.0 && previous_.mode == FlightMode::kArmed) {
      summary_.armed_s += dt;
      for (std::size_t i = 0; i < summary_.constraints.size() && i < previous_.h.size(); ++i) {
        const ConstraintReport& r = summary_.constraints[i];
        if (r.engaged && previous_.h[i] < 0.0) summary_.constraints[i].time_in_violation_s += dt;
      }
      if (previous_.has_truth && truth_monitor_) {
        const std::vector<BarrierRecord>& records = truth_monitor_->summary().barriers;
        for (std::size_t i = 0; i < truth_barriers_.size(); ++i) {
          if (truth_barriers_[i].barrier.shape == BarrierShape::kHorizontalSpeed) continue;
          const double h =
              evaluateBarrier(truth_barriers_[i].barrier, previous_.truth_position_m).h;
          if (records[i].engaged && h < 0.0) truth_violation_s_[i] += dt;
        }
      }
    }
  }
  const double t = row.stamp_s - first_stamp_s_;
  ++summary_.ticks;
  summary_.duration_s = t;
  if (row.just_armed) {
    ++summary_.flights;
    const Expertise e = expertise_.value();
    if (e.duration_s > 0.0) {
      past_integral_[0] += e.roll_rad2 * e.duration_s;
      past_integral_[1] += e.pitch_rad2 * e.duration_s;
      past_integral_[2] += e.thrust_n2 * e.duration_s;
      past_integral_[3] += e.acceleration_m2ps4 * e.duration_s;
      past_duration_s_ += e.duration_s;
      ++past_flights_with_time_;
    }
    expertise_.reset();
  }
  if (row.mode == FlightMode::kArmed) {
    ++summary_.armed_ticks;
    // As RectifierNode::step(): every ARMED tick with a rectifier result.
    if (row.rectified) {
      const RectifierResult& r = row.result;
      expertise_.add(row.stamp_s, r.pilot, r.rectified, r.u_mps2, r.u_hat_mps2);
      ++summary_.rectified_ticks;
      summary_.overridden_ticks += r.overridden ? 1 : 0;
    }
    summary_.relaxed_ticks += row.qp_relaxed ? 1 : 0;
    summary_.failed_ticks += row.rectifier_failed ? 1 : 0;
    for (std::size_t i = 0; i < summary_.constraints.size() && i < row.h.size(); ++i) {
      tally(&summary_.constraints, i, row.h[i], t);
    }
    if (row.has_truth && truth_monitor_) {
      summary_.has_truth = true;
      truth_monitor_->addTruth(t, row.truth_position_m);
    }
  }
  previous_ = row;
  previous_.step = nullptr;  // valid only during the callback
  has_previous_ = true;
}

ReplaySummary FlightAnalyzer::summary() const {
  ReplaySummary s = summary_;
  const Expertise e = expertise_.value();
  if (past_duration_s_ <= 0.0) {
    s.expertise = e;
  } else {
    const double d = past_duration_s_ + e.duration_s;
    s.expertise.duration_s = d;
    s.expertise.roll_rad2 = (past_integral_[0] + e.roll_rad2 * e.duration_s) / d;
    s.expertise.pitch_rad2 = (past_integral_[1] + e.pitch_rad2 * e.duration_s) / d;
    s.expertise.thrust_n2 = (past_integral_[2] + e.thrust_n2 * e.duration_s) / d;
    s.expertise.acceleration_m2ps4 = (past_integral_[3] + e.acceleration_m2ps4 * e.duration_s) / d;
  }
  s.deepest_violation = 0.0;
  for (const ConstraintReport& r : s.constraints) {
    if (r.engaged && -r.min_h > s.deepest_violation) {
      s.deepest_violation = -r.min_h;
      s.deepest_constraint = r.name;
    }
  }
  // Ground truth: FlightMonitor's closest approach (position barriers only).
  s.truth_constraints.clear();
  if (truth_monitor_) {
    const FlightSummary& truth = truth_monitor_->summary();
    for (std::size_t i = 0; i < truth_barriers_.size(); ++i) {
      if (truth_barriers_[i].barrier.shape == BarrierShape::kHorizontalSpeed) continue;
      ConstraintReport r;
      r.name = truth.barriers[i].name;
      r.engaged = truth.barriers[i].engaged;
      if (r.engaged) r.min_h = truth.barriers[i].min_h_m;
      r.min_h_t_s = truth.barriers[i].min_h_time_s;
      r.time_in_violation_s = truth_violation_s_[i];
      s.truth_constraints.push_back(r);
    }
    s.truth_deepest_violation_m = truth.deepest_violation_m;
  }
  return s;
}

}  // namespace cbf_teleop
