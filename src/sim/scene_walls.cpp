// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
#include "cbf_teleop/sim/scene_walls.h"

#include <cmath>

namespace cbf_teleop {

int sceneWalls(const PilotScene& s, const Eigen::Vector2d& p,
               std::array<SceneWall, kMaxSceneWalls>* walls) {
  int n = 0;
  auto add = [&](double distance_m, const Eigen::Vector2d& inward) {
    (*walls)[n].distance_m = distance_m;
    (*walls)[n].inward = inward;
    ++n;
  };
  if (s.kind == PilotSceneKind::kTube) {
    const Eigen::Vector2d d = p - s.tube_center_xy_m;
    const double rho = d.norm();
    const Eigen::Vector2d e_r = rho > 1e-6 ? Eigen::Vector2d(d / rho) : Eigen::Vector2d(1.0, 0.0);
    add(s.tube_outer_radius_m - rho, -e_r);
    add(rho - s.tube_inner_radius_m, e_r);
    return n;
  }
  add(p.x() - s.box_min_m.x(), Eigen::Vector2d(1.0, 0.0));
  add(s.box_max_m.x() - p.x(), Eigen::Vector2d(-1.0, 0.0));
  add(p.y() - s.box_min_m.y(), Eigen::Vector2d(0.0, 1.0));
  add(s.box_max_m.y() - p.y(), Eigen::Vector2d(0.0, -1.0));
  if (s.kind == PilotSceneKind::kObstacle) {
    const Eigen::Vector2d q = p - s.obstacle_center_m.head<2>();
    const Eigen::Vector2d grown =
        s.obstacle_half_extents_m.head<2>() + Eigen::Vector2d::Constant(s.obstacle_clearance_m);
    const Eigen::Vector2d over = q.cwiseAbs() - grown;
    const Eigen::Vector2d sign(q.x() >= 0.0 ? 1.0 : -1.0, q.y() >= 0.0 ? 1.0 : -1.0);
    const Eigen::Vector2d outside = over.cwiseMax(0.0);
    const double dist = outside.norm();
    if (dist > 1e-9) {
      add(dist, Eigen::Vector2d(sign.cwiseProduct(outside) / dist));
    } else if (over.x() > over.y()) {
      add(over.x(), Eigen::Vector2d(sign.x(), 0.0));
    } else {
      add(over.y(), Eigen::Vector2d(0.0, sign.y()));
    }
  }
  return n;
}

SceneWall nearestSceneWall(const PilotScene& scene, const Eigen::Vector2d& xy) {
  std::array<SceneWall, kMaxSceneWalls> walls;
  const int n = sceneWalls(scene, xy, &walls);
  int best = 0;
  for (int i = 1; i < n; ++i) {
    if (walls[i].distance_m < walls[best].distance_m) best = i;
  }
  return walls[best];
}

}  // namespace cbf_teleop
