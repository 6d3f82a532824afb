// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
#include "cbf_teleop/core/command_history.h"

#include <algorithm>

namespace cbf_teleop {
namespace {

/// Adds to (p, v) at the end of a window of length D what an acceleration a held over
/// [τ0, τ1] ⊂ [0, D] of that window does: Δv = a(τ1 − τ0), Δp = a((D − τ0)² − (D − τ1)²)/2.
void accumulate(double a, double tau0, double tau1, double d, double* p, double* v) {
  if (!(tau1 > tau0)) return;
  *v += a * (tau1 - tau0);
  *p += 0.5 * a * ((d - tau0) * (d - tau0) - (d - tau1) * (d - tau1));
}

}  // namespace

void CommandHistory::push(double t_s, const Eigen::Vector3d& u_mps2) {
  if (count_ > 0 && !(t_s > newest(0).t_s)) {
    ring_[(head_ - 1 + kCapacity) % kCapacity].u_mps2 = u_mps2;
    return;
  }
  ring_[head_] = Entry{t_s, u_mps2};
  head_ = (head_ + 1) % kCapacity;
  if (count_ < kCapacity) {
    ++count_;
  } else {
    wrapped_ = true;
  }
}

void CommandHistory::predict(double t_s, double delay_xy_s, double delay_z_s,
                             const Eigen::Vector3d& position_m, const Eigen::Vector3d& velocity_mps,
                             Eigen::Vector3d* predicted_position_m,
                             Eigen::Vector3d* predicted_velocity_mps) const {
  const double delay[3] = {delay_xy_s, delay_xy_s, delay_z_s};
  Eigen::Vector3d p = position_m;
  Eigen::Vector3d v = velocity_mps;
  for (int axis = 0; axis < 3; ++axis) {
    const double d = delay[axis];
    p[axis] += v[axis] * d;
    const double window_start = t_s - d;  // commands sent from here on are still in flight
    // Walk from the newest command back: command i was sent at t_i and held until `end`.
    double end = t_s;
    for (int i = 0; i < count_ && end > window_start; ++i) {
      const Entry& e = newest(i);
      if (e.t_s >= t_s) continue;  // not sent before t_s
      const double begin = std::max(e.t_s, window_start);
      const bool oldest = i == count_ - 1;
      const double from = oldest && wrapped_ ? window_start : begin;
      accumulate(e.u_mps2[axis], from - window_start, end - window_start, d, &p[axis], &v[axis]);
      end = from;
    }
  }
  *predicted_position_m = p;
  *predicted_velocity_mps = v;
}

Eigen::Vector3d CommandHistory::actingAt(double t_s, double delay_xy_s, double delay_z_s) const {
  const double delay[3] = {delay_xy_s, delay_xy_s, delay_z_s};
  Eigen::Vector3d out = Eigen::Vector3d::Zero();
  for (int axis = 0; axis < 3; ++axis) {
    const double sent_by = t_s - delay[axis];
    for (int i = 0; i < count_; ++i) {
      const Entry& e = newest(i);
      if (e.t_s <= sent_by || (i == count_ - 1 && wrapped_)) {
        out[axis] = e.u_mps2[axis];
        break;
      }
    }
  }
  return out;
}

}  // namespace cbf_teleop
