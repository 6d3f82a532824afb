// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
#pragma once

#include <Eigen/Core>

#include "cbf_teleop/sim/pilot_params.h"

namespace cbf_teleop {

/// A point of a path and its first two derivatives with respect to time, world xy.
struct PathReference {
  Eigen::Vector2d p = Eigen::Vector2d::Zero();  ///< [m]
  Eigen::Vector2d v = Eigen::Vector2d::Zero();  ///< [m/s]
  Eigen::Vector2d a = Eigen::Vector2d::Zero();  ///< [m/s²]
};

/// The closed path the expert and the novice fly in a scene (see PilotProfile::kExpert), world
/// xy [m], as a function of a parameter φ with period period(): box: a figure-eight (±0.55 of the
/// half-width in x, ±0.35 in y) about the centre; tube: the mid-radius circle; obstacle scene: a
/// rounded rectangle about the obstacle that splits each gap between a wall and the clearance
/// surface wall : obstacle = 0.25 : 0.35, φ its arc length.
class PilotPath {
 public:
  PilotPath() = default;
  /// Precondition: the scene passes PilotParams::validate().
  explicit PilotPath(const PilotScene& scene);

  /// The point at φ and its first two derivatives with respect to φ.
  void at(double phi, Eigen::Vector2d* p, Eigen::Vector2d* dp, Eigen::Vector2d* ddp) const;
  /// φ in [0, period()) of the path point nearest `xy`, among 720 evenly spaced.
  double nearestParameter(const Eigen::Vector2d& xy) const;
  /// Rounded rectangle: the midpoint of its face (a compass direction along an axis) or of its
  /// corner arc (a diagonal) in `direction`, from the centre.
  Eigen::Vector2d station(const Eigen::Vector2d& direction) const;
  /// Flying the path from φ0 for tau_s [s]: φ̇ ramps up from 0 with a cubic smoothstep over
  /// ramp_s [s] to the rate at which the speed never exceeds speed_mps [m/s], then holds it.
  PathReference reference(double phi0, double tau_s, double speed_mps, double ramp_s) const;

  double period() const { return period_; }

 private:
  enum class Shape { kFigureEight, kCircle, kRoundedRectangle };

  Shape shape_ = Shape::kCircle;
  Eigen::Vector2d center_ = Eigen::Vector2d::Zero();
  double a_m_ = 0.0, b_m_ = 0.0;  ///< Half sizes (figure-eight, rounded rectangle).
  double radius_m_ = 0.0;         ///< Circle radius or corner radius.
  double period_ = 0.0;           ///< Period of the path parameter.
  double max_rate_ = 1.0;         ///< max |dp/dφ| [m per unit of φ].
};

}  // namespace cbf_teleop
