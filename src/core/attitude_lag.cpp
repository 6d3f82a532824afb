// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
#include "cbf_teleop/core/attitude_lag.h"

#include <algorithm>
#include <cmath>

namespace cbf_teleop {
namespace {

/// Longest integration substep [s]: the lags are ≥ a few tens of ms, the commands 1–10 ms apart.
constexpr double kMaxSubstep_s = 0.005;

/// The share of the way a first-order lag of time constant tau_s moves towards its input in
/// dt_s (1 for tau_s = 0).
double lagShare(double dt_s, double tau_s) {
  return tau_s > 0.0 ? 1.0 - std::exp(-dt_s / tau_s) : 1.0;
}

Eigen::Vector2d rotate(double yaw_rad, const Eigen::Vector2d& v) {
  const double c = std::cos(yaw_rad), s = std::sin(yaw_rad);
  return Eigen::Vector2d(c * v.x() - s * v.y(), s * v.x() + c * v.y());
}

}  // namespace

void LagPredictor::reset() {
  head_ = 0;
  count_ = 0;
  wrapped_ = false;
  thrust_t_s_ = 0.0;
  thrust_n_ = 0.0;
  thrust_started_ = false;
}

void LagPredictor::push(double t_s, const Eigen::Vector2d& horizontal_yaw_frame_mps2,
                        double vertical_mps2, double thrust_n, double yaw_rate_radps) {
  const Entry e{t_s, horizontal_yaw_frame_mps2, vertical_mps2, thrust_n, yaw_rate_radps};
  if (count_ > 0 && !(t_s > oldest(count_ - 1).t_s)) {
    ring_[(head_ - 1 + kCapacity) % kCapacity] = e;
    return;
  }
  ring_[head_] = e;
  head_ = (head_ + 1) % kCapacity;
  if (count_ < kCapacity) {
    ++count_;
  } else {
    wrapped_ = true;
  }
}

LagPredictor::Entry LagPredictor::actingAt(double s) const {
  for (int i = count_ - 1; i >= 0; --i) {
    const Entry& e = oldest(i);
    if (e.t_s <= s || (i == 0 && wrapped_)) return e;
  }
  return Entry{};
}

double LagPredictor::thrustAt(double t_s, const LagTiming& timing) {
  if (!thrust_started_) {
    thrust_started_ = true;
    thrust_t_s_ = t_s;
    thrust_n_ = 0.0;
  }
  while (t_s > thrust_t_s_) {
    const double dt = std::min(kMaxSubstep_s, t_s - thrust_t_s_);
    const double input = actingAt(thrust_t_s_ + 0.5 * dt - timing.radio_latency_s).thrust_n;
    thrust_n_ += (input - thrust_n_) * lagShare(dt, timing.motor_time_constant_s);
    thrust_t_s_ += dt;
  }
  return thrust_n_;
}

LagPrediction LagPredictor::predict(const LagStart& start, const LagTiming& timing,
                                    double horizon_xy_s, double horizon_z_s,
                                    double heading_lead_s) const {
  LagPrediction out;
  const double delay_s = timing.radio_latency_s + timing.attitude_dead_time_s;
  const double t_now = start.t_s;
  const double t_end = t_now + horizon_xy_s;
  // The commanded yaw rate realised by the time of the measurement: the one acting a dead time
  // and one yaw lag before it.
  double s = t_now - start.attitude_age_s;
  Eigen::Vector2d b = start.horizontal_mps2;
  double yaw = start.yaw_rad;
  // The yaw rate the firmware is given at at_s: a command in flight, or the one decided now.
  const auto yawRateInput = [&](double at_s) {
    return at_s - delay_s >= t_now ? start.yaw_rate_radps : actingAt(at_s - delay_s).yaw_rate_radps;
  };
  double yaw_rate = yawRateInput(s - timing.yaw_rate_time_constant_s);
  Eigen::Vector2d p = start.position_m.head<2>();
  Eigen::Vector2d v = start.velocity_mps.head<2>();
  const Eigen::Vector2d bias_xy = start.bias_mps2.head<2>();
  while (s < t_end - 1e-12) {
    const double to =
        s < t_now ? std::min(t_now, s + kMaxSubstep_s) : std::min(t_end, s + kMaxSubstep_s);
    const double dt = to - s;
    const double mid = s + 0.5 * dt;
    // Inputs at the midpoint: the command sent a delay earlier (the last one sent holds).
    const Eigen::Vector2d b_in = actingAt(mid - delay_s).horizontal_mps2;
    const double yaw_in = yawRateInput(mid);
    const Eigen::Vector2d b_next = b + (b_in - b) * lagShare(dt, timing.attitude_time_constant_s);
    const double rate_next =
        yaw_rate + (yaw_in - yaw_rate) * lagShare(dt, timing.yaw_rate_time_constant_s);
    const double yaw_next = yaw + 0.5 * (yaw_rate + rate_next) * dt;
    if (s >= t_now - 1e-12) {
      // Trapezoid of the world-frame acceleration over the substep.
      const Eigen::Vector2d a0 = rotate(yaw, b) + bias_xy;
      const Eigen::Vector2d a1 = rotate(yaw_next, b_next) + bias_xy;
      p += v * dt + dt * dt * (a0 / 3.0 + a1 / 6.0);
      v += 0.5 * (a0 + a1) * dt;
    }
    b = b_next;
    yaw_rate = rate_next;
    yaw = yaw_next;
    s = to;
  }
  out.position_m.head<2>() = p;
  out.velocity_mps.head<2>() = v;
  out.acceleration_mps2.head<2>() = rotate(yaw, b) + bias_xy;
  // The heading when a command decided now has been realised.
  for (double lead = 0.0; lead < heading_lead_s - 1e-12;) {
    const double dt = std::min(kMaxSubstep_s, heading_lead_s - lead);
    const double yaw_in = yawRateInput(s + lead + 0.5 * dt);
    const double rate_next =
        yaw_rate + (yaw_in - yaw_rate) * lagShare(dt, timing.yaw_rate_time_constant_s);
    yaw += 0.5 * (yaw_rate + rate_next) * dt;
    yaw_rate = rate_next;
    lead += dt;
  }
  out.yaw_rad = yaw;

  // Vertical: the acceleration now moves towards the commanded one through the motor lag.
  double a = start.vertical_mps2;
  double z = start.position_m.z(), vz = start.velocity_mps.z();
  for (double t = t_now; t < t_now + horizon_z_s - 1e-12;) {
    const double dt = std::min(kMaxSubstep_s, t_now + horizon_z_s - t);
    const double a_in = actingAt(t + 0.5 * dt - timing.radio_latency_s).vertical_mps2;
    const double a_next = a + (a_in - a) * lagShare(dt, timing.motor_time_constant_s);
    const double a0 = a + start.bias_mps2.z(), a1 = a_next + start.bias_mps2.z();
    z += vz * dt + dt * dt * (a0 / 3.0 + a1 / 6.0);
    vz += 0.5 * (a0 + a1) * dt;
    a = a_next;
    t += dt;
  }
  out.position_m.z() = z;
  out.velocity_mps.z() = vz;
  out.acceleration_mps2.z() = a + start.bias_mps2.z();
  return out;
}

}  // namespace cbf_teleop
