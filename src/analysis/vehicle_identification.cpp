// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
#include "cbf_teleop/analysis/vehicle_identification.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "cbf_teleop/core/angles.h"
#include "cbf_teleop/core/attitude_map.h"
#include "cbf_teleop/core/flight_supervisor.h"

namespace cbf_teleop {
namespace {

bool positive(double v) { return std::isfinite(v) && v > 0.0; }

/// Index of the latest command at or before t_s, or −1; `hint` moves forward only.
int commandAt(const std::vector<TimedCommand>& commands, double t_s, int hint) {
  int j = std::max(hint, -1);
  while (j + 1 < static_cast<int>(commands.size()) && commands[j + 1].t_s <= t_s) ++j;
  return j;
}

bool flying(const TimedCommand& c) { return c.command.thrust_pwm >= kFirmwareThrustDeadbandPwm; }

/// A stretch of poses [begin, end) flown under commands, with the command index at its start.
struct Stretch {
  int begin = 0;
  int end = 0;
};

/// Flying stretches: consecutive poses under a flying command no older than 0.1 s, with no pose
/// gap above 0.05 s.
std::vector<Stretch> flyingStretches(const std::vector<TimedPose>& poses,
                                     const std::vector<TimedCommand>& commands) {
  std::vector<Stretch> out;
  int j = -1;
  Stretch current{-1, -1};
  for (int i = 0; i < static_cast<int>(poses.size()); ++i) {
    j = commandAt(commands, poses[i].t_s, j);
    const bool ok = j >= 0 && flying(commands[j]) && poses[i].t_s - commands[j].t_s <= 0.1 &&
                    (current.begin < 0 || poses[i].t_s - poses[i - 1].t_s <= 0.05);
    if (ok && current.begin < 0) current = Stretch{i, i + 1};
    if (ok) {
      current.end = i + 1;
    } else if (current.begin >= 0) {
      if (current.end - current.begin >= 3) out.push_back(current);
      current = Stretch{-1, -1};
      if (j >= 0 && flying(commands[j]) && poses[i].t_s - commands[j].t_s <= 0.1) {
        current = Stretch{i, i + 1};
      }
    }
  }
  if (current.begin >= 0 && current.end - current.begin >= 3) out.push_back(current);
  return out;
}

Eigen::Vector2d rollPitch(const Eigen::Quaterniond& q) {
  const Eigen::Vector3d e = eulerZxyFromRotation(q.normalized().toRotationMatrix());
  return Eigen::Vector2d(e.x(), e.y());
}

/// First-order fit for one τ: sum of squared residuals after the best offsets (returned).
double attitudeSse(const std::vector<TimedPose>& poses, const std::vector<TimedCommand>& commands,
                   const std::vector<Stretch>& stretches,
                   const std::vector<Eigen::Vector2d>& measured, double tau_s,
                   Eigen::Vector2d* offsets) {
  // For each pose: r = measured − (response from the stretch's first measured angle to the
  // commands), s = response to a unit constant input from 0. Then b = Σ s·r / Σ s² per axis.
  double ss = 0.0;
  Eigen::Vector2d sr = Eigen::Vector2d::Zero();
  Eigen::Vector2d rr = Eigen::Vector2d::Zero();
  for (const Stretch& st : stretches) {
    Eigen::Vector2d x = measured[st.begin];
    double s = 0.0;
    int j = commandAt(commands, poses[st.begin].t_s, -1);
    for (int i = st.begin + 1; i < st.end; ++i) {
      double t = poses[i - 1].t_s;
      // Hold each command from its stamp; advance through the ones inside this interval.
      while (true) {
        const double next = j + 1 < static_cast<int>(commands.size())
                                ? std::min(commands[j + 1].t_s, poses[i].t_s)
                                : poses[i].t_s;
        const double decay = std::exp(-(next - t) / tau_s);
        const Eigen::Vector2d u(commands[j].command.roll_rad, commands[j].command.pitch_rad);
        x = u + (x - u) * decay;
        s = 1.0 + (s - 1.0) * decay;
        t = next;
        if (j + 1 < static_cast<int>(commands.size()) && commands[j + 1].t_s <= poses[i].t_s) {
          ++j;
        } else {
          break;
        }
      }
      const Eigen::Vector2d r = measured[i] - x;
      ss += s * s;
      sr += s * r;
      rr += r.cwiseProduct(r);
    }
  }
  const Eigen::Vector2d b = ss > 0.0 ? Eigen::Vector2d(sr / ss) : Eigen::Vector2d::Zero();
  if (offsets != nullptr) *offsets = b;
  // Σ(r − b·s)² = Σr² − 2b·Σsr + b²·Σs² per axis.
  return (rr - 2.0 * b.cwiseProduct(sr) + b.cwiseProduct(b) * ss).sum();
}

}  // namespace

std::vector<std::string> IdentificationParams::validate() const {
  std::vector<std::string> e;
  for (const std::string& t : thrust_map.validate()) e.push_back("thrust_map." + t);
  if (!positive(configured_mass_kg)) e.emplace_back("configured_mass_kg: must be > 0");
  if (!positive(hover_max_speed_mps)) e.emplace_back("hover_max_speed_mps: must be > 0");
  if (!positive(hover_max_tilt_rad)) e.emplace_back("hover_max_tilt_rad: must be > 0");
  if (!positive(hover_min_segment_s)) e.emplace_back("hover_min_segment_s: must be > 0");
  if (!positive(hover_min_total_s)) e.emplace_back("hover_min_total_s: must be > 0");
  if (!positive(velocity_window_s)) e.emplace_back("velocity_window_s: must be > 0");
  if (!(positive(max_time_constant_s) && max_time_constant_s > 0.005)) {
    e.emplace_back("max_time_constant_s: must be > 0.005");
  }
  if (!positive(min_attitude_excitation_rad)) {
    e.emplace_back("min_attitude_excitation_rad: must be > 0");
  }
  return e;
}

HoverFit identifyHover(const std::vector<TimedPose>& poses,
                       const std::vector<TimedCommand>& commands,
                       const IdentificationParams& params) {
  HoverFit fit;
  const int n = static_cast<int>(poses.size());
  if (n < 3 || commands.empty()) {
    fit.message = "hover: not enough poses or commands";
    return fit;
  }
  // Central-difference velocity over velocity_window_s.
  std::vector<Eigen::Vector3d> v(n, Eigen::Vector3d::Zero());
  std::vector<bool> hover(n, false);
  int lo = 0, hi = 0, j = -1;
  const double half = 0.5 * params.velocity_window_s;
  for (int i = 0; i < n; ++i) {
    while (poses[i].t_s - poses[lo].t_s > half) ++lo;
    while (hi + 1 < n && poses[hi + 1].t_s - poses[i].t_s <= half) ++hi;
    hi = std::max(hi, i);
    const double dt = poses[hi].t_s - poses[lo].t_s;
    if (dt <= 0.0) continue;
    v[i] = (poses[hi].position_m - poses[lo].position_m) / dt;
    j = commandAt(commands, poses[i].t_s, j);
    const double tilt = tiltAngle(poses[i].orientation.normalized().toRotationMatrix());
    hover[i] = j >= 0 && flying(commands[j]) && poses[i].t_s - commands[j].t_s <= 0.1 &&
               v[i].norm() < params.hover_max_speed_mps && tilt < params.hover_max_tilt_rad &&
               lo < i && hi > i;
  }
  // Hover stretches: ∫F·cos(tilt) dt against g·T + Δv_z.
  double thrust_impulse = 0.0, weight_impulse = 0.0, pwm_time = 0.0;
  j = -1;
  for (int a = 0; a < n;) {
    if (!hover[a]) {
      ++a;
      continue;
    }
    int b = a;
    while (b + 1 < n && hover[b + 1] && poses[b + 1].t_s - poses[b].t_s <= 0.05) ++b;
    const double T = poses[b].t_s - poses[a].t_s;
    if (T >= params.hover_min_segment_s) {
      double impulse = 0.0, pwm_integral = 0.0;
      int jj = commandAt(commands, poses[a].t_s, -1);
      for (int i = a; i < b; ++i) {
        jj = commandAt(commands, poses[i].t_s, jj);
        const double h = poses[i + 1].t_s - poses[i].t_s;
        const double pwm = commands[jj].command.thrust_pwm;
        const double tilt0 = tiltAngle(poses[i].orientation.normalized().toRotationMatrix());
        const double tilt1 = tiltAngle(poses[i + 1].orientation.normalized().toRotationMatrix());
        impulse +=
            pwmToThrust(params.thrust_map, pwm) * 0.5 * (std::cos(tilt0) + std::cos(tilt1)) * h;
        pwm_integral += pwm * h;
      }
      thrust_impulse += impulse;
      weight_impulse += kGravity_mps2 * T + (v[b].z() - v[a].z());
      pwm_time += pwm_integral;
      fit.duration_s += T;
      ++fit.segments;
    }
    a = b + 1;
  }
  if (fit.duration_s < params.hover_min_total_s || !(weight_impulse > 0.0)) {
    char text[160];
    std::snprintf(text, sizeof(text),
                  "hover: only %.1f s of hover (need %.1f s below %.2f m/s and %.0f deg tilt)",
                  fit.duration_s, params.hover_min_total_s, params.hover_max_speed_mps,
                  params.hover_max_tilt_rad * kRadToDeg);
    fit.message = text;
    return fit;
  }
  fit.mass_kg = thrust_impulse / weight_impulse;
  fit.mean_pwm = pwm_time / fit.duration_s;
  fit.thrust_scale = params.configured_mass_kg / fit.mass_kg;
  fit.ok = std::isfinite(fit.mass_kg) && fit.mass_kg > 0.0;
  char text[160];
  std::snprintf(text, sizeof(text), "hover: %.1f s in %d stretches, mean %.0f PWM", fit.duration_s,
                fit.segments, fit.mean_pwm);
  fit.message = text;
  return fit;
}

AttitudeFit identifyAttitude(const std::vector<TimedPose>& poses,
                             const std::vector<TimedCommand>& commands,
                             const IdentificationParams& params) {
  AttitudeFit fit;
  const std::vector<Stretch> stretches = flyingStretches(poses, commands);
  std::vector<Eigen::Vector2d> measured(poses.size());
  for (std::size_t i = 0; i < poses.size(); ++i) measured[i] = rollPitch(poses[i].orientation);
  // Excitation: the spread of the commanded angles over the flying stretches.
  Eigen::Vector2d sum = Eigen::Vector2d::Zero(), sum2 = Eigen::Vector2d::Zero();
  int count = 0;
  for (const Stretch& st : stretches) {
    fit.duration_s += poses[st.end - 1].t_s - poses[st.begin].t_s;
    int j = -1;
    for (int i = st.begin; i < st.end; ++i) {
      j = commandAt(commands, poses[i].t_s, j);
      const Eigen::Vector2d u(commands[j].command.roll_rad, commands[j].command.pitch_rad);
      sum += u;
      sum2 += u.cwiseProduct(u);
      ++count;
    }
  }
  const double spread =
      count > 1 ? std::sqrt(std::max(
                      0.0, (sum2 / count - (sum / count).cwiseProduct(sum / count)).maxCoeff()))
                : 0.0;
  if (spread < params.min_attitude_excitation_rad) {
    char text[160];
    std::snprintf(text, sizeof(text),
                  "attitude: commanded roll/pitch spread %.2f deg over %.1f s of flight (need "
                  "%.1f deg: fly a few stick steps)",
                  spread * kRadToDeg, fit.duration_s,
                  params.min_attitude_excitation_rad * kRadToDeg);
    fit.message = text;
    return fit;
  }
  auto sse = [&](double tau) {
    return attitudeSse(poses, commands, stretches, measured, tau, nullptr);
  };
  // Coarse log grid, then golden section around the best point.
  const double lo_tau = 0.005, hi_tau = params.max_time_constant_s;
  constexpr int kGrid = 120;
  double best_tau = lo_tau, best = std::numeric_limits<double>::infinity();
  const double ratio = std::pow(hi_tau / lo_tau, 1.0 / (kGrid - 1));
  for (int k = 0; k < kGrid; ++k) {
    const double tau = lo_tau * std::pow(ratio, k);
    const double e = sse(tau);
    if (e < best) {
      best = e;
      best_tau = tau;
    }
  }
  double a = std::max(lo_tau, best_tau / ratio), b = std::min(hi_tau, best_tau * ratio);
  const double g = 0.5 * (std::sqrt(5.0) - 1.0);
  double c = b - g * (b - a), d = a + g * (b - a);
  double fc = sse(c), fd = sse(d);
  for (int k = 0; k < 60; ++k) {
    if (fc < fd) {
      b = d;
      d = c;
      fd = fc;
      c = b - g * (b - a);
      fc = sse(c);
    } else {
      a = c;
      c = d;
      fc = fd;
      d = a + g * (b - a);
      fd = sse(d);
    }
  }
  fit.time_constant_s = 0.5 * (a + b);
  Eigen::Vector2d offsets;
  const double e = attitudeSse(poses, commands, stretches, measured, fit.time_constant_s, &offsets);
  fit.roll_offset_rad = offsets.x();
  fit.pitch_offset_rad = offsets.y();
  fit.rms_error_rad = count > 0 ? std::sqrt(std::max(0.0, e) / (2.0 * count)) : 0.0;
  fit.ok = fit.time_constant_s < 0.99 * hi_tau && fit.time_constant_s > 1.01 * lo_tau;
  char text[200];
  std::snprintf(text, sizeof(text), "attitude: %.1f s of flight in %zu stretches, rms %.2f deg%s",
                fit.duration_s, stretches.size(), fit.rms_error_rad * kRadToDeg,
                fit.ok ? "" : "; the fit hit the end of its range, the flight explains no lag");
  fit.message = text;
  return fit;
}

}  // namespace cbf_teleop
