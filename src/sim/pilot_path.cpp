// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
#include "cbf_teleop/sim/pilot_path.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "cbf_teleop/core/angles.h"

namespace cbf_teleop {
namespace {

constexpr double kWallMarginShare = 0.25 / 0.60;  // Gap split of the obstacle loop.
constexpr double kMaxCornerRadius_m = 0.3;

}  // namespace

PilotPath::PilotPath(const PilotScene& s) {
  const Eigen::Vector2d lo = s.box_min_m.head<2>(), hi = s.box_max_m.head<2>();
  switch (s.kind) {
    case PilotSceneKind::kBox:
      shape_ = Shape::kFigureEight;
      center_ = 0.5 * (lo + hi);
      a_m_ = 0.55 * 0.5 * (hi.x() - lo.x());
      b_m_ = 0.35 * 0.5 * (hi.y() - lo.y());
      period_ = 2.0 * kPi;
      max_rate_ = std::hypot(a_m_, 2.0 * b_m_);
      break;
    case PilotSceneKind::kTube:
      shape_ = Shape::kCircle;
      center_ = s.tube_center_xy_m;
      radius_m_ = 0.5 * (s.tube_inner_radius_m + s.tube_outer_radius_m);
      period_ = 2.0 * kPi;
      max_rate_ = radius_m_;
      break;
    case PilotSceneKind::kObstacle: {
      // Each gap between the clearance surface (within the obstacle grown by the clearance) and
      // a wall is split wall : obstacle = 0.25 : 0.35.
      const Eigen::Vector2d c = s.obstacle_center_m.head<2>();
      const Eigen::Vector2d grown =
          s.obstacle_half_extents_m.head<2>() + Eigen::Vector2d::Constant(s.obstacle_clearance_m);
      const Eigen::Vector2d gap_hi = hi - (c + grown), gap_lo = (c - grown) - lo;
      const Eigen::Vector2d top = hi - kWallMarginShare * gap_hi;
      const Eigen::Vector2d bottom = lo + kWallMarginShare * gap_lo;
      shape_ = Shape::kRoundedRectangle;
      center_ = 0.5 * (top + bottom);
      a_m_ = 0.5 * (top.x() - bottom.x());
      b_m_ = 0.5 * (top.y() - bottom.y());
      radius_m_ = std::min(kMaxCornerRadius_m, 0.9 * std::min(a_m_, b_m_));
      period_ = 4.0 * (a_m_ - radius_m_) + 4.0 * (b_m_ - radius_m_) + 2.0 * kPi * radius_m_;
      max_rate_ = 1.0;  // Arc length.
      break;
    }
  }
}

void PilotPath::at(double phi, Eigen::Vector2d* p, Eigen::Vector2d* dp,
                   Eigen::Vector2d* ddp) const {
  switch (shape_) {
    case Shape::kCircle: {
      const Eigen::Vector2d u(std::cos(phi), std::sin(phi));
      *p = center_ + radius_m_ * u;
      *dp = radius_m_ * Eigen::Vector2d(-u.y(), u.x());
      *ddp = -radius_m_ * u;
      return;
    }
    case Shape::kFigureEight: {
      const double s1 = std::sin(phi), c1 = std::cos(phi);
      const double s2 = std::sin(2.0 * phi), c2 = std::cos(2.0 * phi);
      *p = center_ + Eigen::Vector2d(a_m_ * s1, b_m_ * s2);
      *dp = Eigen::Vector2d(a_m_ * c1, 2.0 * b_m_ * c2);
      *ddp = Eigen::Vector2d(-a_m_ * s1, -4.0 * b_m_ * s2);
      return;
    }
    case Shape::kRoundedRectangle:
      break;
  }
  // Arc length from the start of the first corner arc (+x, +y quadrant), counter-clockwise:
  // arc q, then the straight side to the next corner.
  const double r = radius_m_;
  const double ax = a_m_ - r, by = b_m_ - r;
  const Eigen::Vector2d corners[4] = {{ax, by}, {-ax, by}, {-ax, -by}, {ax, -by}};
  double s = std::fmod(phi, period_);
  if (s < 0.0) s += period_;
  // r > 0: the constructor makes it at most 0.9 × the smaller half size, which is positive.
  for (int q = 0; q < 4; ++q) {
    const double arc = 0.5 * kPi * r;
    if (s < arc) {
      const double ang = 0.5 * kPi * q + s / r;
      const Eigen::Vector2d u(std::cos(ang), std::sin(ang));
      *p = center_ + corners[q] + r * u;
      *dp = Eigen::Vector2d(-u.y(), u.x());
      *ddp = -u / r;
      return;
    }
    s -= arc;
    const Eigen::Vector2d side = corners[(q + 1) % 4] - corners[q];
    const double len = side.norm();
    if (s < len || q == 3) {
      const double ang = 0.5 * kPi * (q + 1);
      const Eigen::Vector2d t = side / len;
      *p = center_ + corners[q] + r * Eigen::Vector2d(std::cos(ang), std::sin(ang)) +
           t * std::min(s, len);
      *dp = t;
      *ddp = Eigen::Vector2d::Zero();
      return;
    }
    s -= len;
  }
}

double PilotPath::nearestParameter(const Eigen::Vector2d& xy) const {
  constexpr int kSamples = 720;
  double best = 0.0, best_d2 = std::numeric_limits<double>::infinity();
  Eigen::Vector2d p, dp, ddp;
  for (int i = 0; i < kSamples; ++i) {
    const double phi = period_ * i / kSamples;
    at(phi, &p, &dp, &ddp);
    const double d2 = (p - xy).squaredNorm();
    if (d2 < best_d2) {
      best_d2 = d2;
      best = phi;
    }
  }
  return best;
}

Eigen::Vector2d PilotPath::station(const Eigen::Vector2d& direction) const {
  // Compass directions only: a face midpoint or a corner-arc midpoint of the loop.
  const double r = radius_m_;
  const double sx = direction.x() > 1e-9 ? 1.0 : (direction.x() < -1e-9 ? -1.0 : 0.0);
  const double sy = direction.y() > 1e-9 ? 1.0 : (direction.y() < -1e-9 ? -1.0 : 0.0);
  if (sx == 0.0 || sy == 0.0) {
    return center_ + Eigen::Vector2d(sx * a_m_, sy * b_m_);
  }
  const double k = 1.0 - std::sqrt(0.5);
  return center_ + Eigen::Vector2d(sx * (a_m_ - k * r), sy * (b_m_ - k * r));
}

PathReference PilotPath::reference(double phi0, double tau_s, double speed_mps,
                                   double ramp_s) const {
  // φ̇ ramps from 0 to ω with a cubic smoothstep over ramp_s; ω bounds the speed by speed_mps.
  const double w = speed_mps / max_rate_;
  double phi, rate, accel;
  if (tau_s <= 0.0) {
    phi = phi0;
    rate = accel = 0.0;
  } else if (tau_s < ramp_s) {
    const double x = tau_s / ramp_s;
    phi = phi0 + w * ramp_s * (x * x * x - 0.5 * x * x * x * x);
    rate = w * x * x * (3.0 - 2.0 * x);
    accel = w * 6.0 * x * (1.0 - x) / ramp_s;
  } else {
    phi = phi0 + w * (0.5 * ramp_s + (tau_s - ramp_s));
    rate = w;
    accel = 0.0;
  }
  Eigen::Vector2d p, dp, ddp;
  at(phi, &p, &dp, &ddp);
  PathReference ref;
  ref.p = p;
  ref.v = dp * rate;
  ref.a = ddp * (rate * rate) + dp * accel;
  return ref;
}

}  // namespace cbf_teleop
