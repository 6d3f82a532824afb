// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
#include "cbf_teleop/sim/yawing_slammer.h"

#include <array>
#include <cmath>

#include "cbf_teleop/core/angles.h"
#include "cbf_teleop/sim/random.h"
#include "cbf_teleop/sim/scene_walls.h"

namespace cbf_teleop {
namespace {

constexpr double kMinAttack_s = 2.0, kMaxAttack_s = 5.0;
constexpr double kSlideDistance_m = 0.2;  // Sliding starts this close to the nearest wall.
constexpr double kMinSlide_s = 0.4, kMaxSlide_s = 1.2;
constexpr double kMinYawHold_s = 0.3, kMaxYawHold_s = 1.5;
constexpr double kMinHeightHold_s = 0.5, kMaxHeightHold_s = 2.0;
constexpr double kMinSlam_s = 0.2, kMaxSlam_s = 0.6;
constexpr double kHeightMargin_m = 0.03;
constexpr double kPast = 0.1;  // How far past the boundary the target lies (box: of the half size).
constexpr double kTubeInward = 0.7;  // Into a tube wall, relative to the along component.

}  // namespace

YawingSlammer::YawingSlammer(const PilotScene& scene, std::uint64_t seed)
    : scene_(scene), rng_(seed) {}

double YawingSlammer::uniform() { return uniform01(&rng_); }

void YawingSlammer::pickAttack(double tau_s) {
  const PilotScene& s = scene_;
  ++attack_;
  attack_end_s_ = tau_s + uniform(kMinAttack_s, kMaxAttack_s);
  sliding_ = false;
  if (s.kind == PilotSceneKind::kTube) {
    const double azimuth = uniform(-kPi, kPi);
    const bool outer = uniform() < 0.5;
    const Eigen::Vector2d u(std::cos(azimuth), std::sin(azimuth));
    target_xy_m_ = s.tube_center_xy_m +
                   (outer ? s.tube_outer_radius_m + kPast : s.tube_inner_radius_m - kPast) * u;
    return;
  }
  const bool obstacle = s.kind == PilotSceneKind::kObstacle && uniform() < 0.5;
  const Eigen::Vector2d centre = obstacle
                                     ? Eigen::Vector2d(s.obstacle_center_m.head<2>())
                                     : Eigen::Vector2d(0.5 * (s.box_min_m + s.box_max_m).head<2>());
  // A face (anywhere along it) or a corner; for the obstacle, a point inside it: the slide
  // starts at its clearance surface.
  const Eigen::Vector2d half =
      obstacle ? Eigen::Vector2d(0.5 * s.obstacle_half_extents_m.head<2>())
               : Eigen::Vector2d((1.0 + kPast) * 0.5 * (s.box_max_m - s.box_min_m).head<2>());
  const int feature = static_cast<int>(std::floor(8.0 * uniform()));
  const double along = uniform(-1.0, 1.0);
  Eigen::Vector2d d;
  if (feature < 4) {
    const int axis = feature % 2;
    d[axis] = feature < 2 ? 1.0 : -1.0;
    d[1 - axis] = along;
  } else {
    d = Eigen::Vector2d(feature % 2 == 0 ? 1.0 : -1.0, feature < 6 ? 1.0 : -1.0);
  }
  target_xy_m_ = centre + d.cwiseProduct(half);
}

SlammerDecision YawingSlammer::next(double tau_s, const Eigen::Vector2d& seen_xy_m) {
  if (tau_s >= attack_end_s_) pickAttack(tau_s);
  if (tau_s >= yaw_flip_s_) {
    const double magnitude = uniform(kSlammerMinYawStick, kSlammerMaxYawStick);
    yaw_stick_ = yaw_stick_ > 0.0 ? -magnitude : magnitude;
    yaw_flip_s_ = tau_s + uniform(kMinYawHold_s, kMaxYawHold_s);
  }
  if (tau_s >= thrust_end_s_) {
    const double r = uniform();
    thrust_mode_ = r < 0.6 ? 0 : (r < 0.8 ? 1 : -1);
    height_m_ =
        uniform(scene_.box_min_m.z() + kHeightMargin_m, scene_.box_max_m.z() - kHeightMargin_m);
    thrust_end_s_ = tau_s + (thrust_mode_ == 0 ? uniform(kMinHeightHold_s, kMaxHeightHold_s)
                                               : uniform(kMinSlam_s, kMaxSlam_s));
  }
  std::array<SceneWall, kMaxSceneWalls> walls;
  const int num_walls = sceneWalls(scene_, seen_xy_m, &walls);
  int nearest = 0, second = -1;
  for (int i = 1; i < num_walls; ++i) {
    if (walls[i].distance_m < walls[nearest].distance_m) {
      second = nearest;
      nearest = i;
    } else if (second < 0 || walls[i].distance_m < walls[second].distance_m) {
      second = i;
    }
  }
  if (!sliding_ && walls[nearest].distance_m < kSlideDistance_m) {
    sliding_ = true;
    slide_flip_s_ = tau_s;
  }
  SlammerDecision out;
  if (sliding_) {
    if (tau_s >= slide_flip_s_) {
      slide_sign_ = -slide_sign_;
      slide_flip_s_ = tau_s + uniform(kMinSlide_s, kMaxSlide_s);
    }
    const SceneWall& w = walls[nearest];
    const Eigen::Vector2d along(-w.inward.y(), w.inward.x());
    Eigen::Vector2d into = -w.inward;
    if (scene_.kind == PilotSceneKind::kTube) {
      into *= kTubeInward;
    } else if (second >= 0 && walls[second].distance_m < kSlideDistance_m) {
      into -= walls[second].inward;  // A corner: into both walls.
    }
    out.direction = into + slide_sign_ * along;
  } else {
    out.direction = target_xy_m_ - seen_xy_m;
  }
  out.yaw_stick = yaw_stick_;
  out.thrust_mode = thrust_mode_;
  out.height_m = height_m_;
  out.sliding = sliding_;
  out.target_xy_m = target_xy_m_;
  out.attack = attack_;
  return out;
}

}  // namespace cbf_teleop
