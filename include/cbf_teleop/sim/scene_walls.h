// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
#pragma once

#include <array>

#include <Eigen/Core>

#include "cbf_teleop/sim/pilot_params.h"

// The horizontal walls of a scene as a pilot sees them: how far each is and which way is away
// from it. What the novice's overcorrection and the yawing slammer's slides are judged by.

namespace cbf_teleop {

/// One horizontal boundary of a scene seen from a point.
struct SceneWall {
  double distance_m = 0.0;  ///< To the wall [m]: > 0 inside the safe set, < 0 past the wall.
  /// Unit, world xy: the way into the safe set, away from the wall (the wall's inward normal).
  Eigen::Vector2d inward = Eigen::Vector2d::Zero();
};

/// Most walls a scene has: the box's four faces and the obstacle.
constexpr int kMaxSceneWalls = 5;

/// The walls of `scene` seen from xy (world [m]), in this order: tube: the outer and the inner
/// cylinder; box and obstacle scene: the faces x_min, x_max, y_min, y_max; obstacle scene: then
/// the obstacle grown by its clearance (a box that contains the clearance surface; inside it the
/// distance is the largest face's overshoot, negative). Returns how many were written. The
/// floor and ceiling are not walls here.
int sceneWalls(const PilotScene& scene, const Eigen::Vector2d& xy,
               std::array<SceneWall, kMaxSceneWalls>* walls);

/// The wall of sceneWalls() with the smallest distance.
SceneWall nearestSceneWall(const PilotScene& scene, const Eigen::Vector2d& xy);

}  // namespace cbf_teleop
