// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
#include "cbf_teleop/sim/pilot_params.h"

#include <cmath>
#include <string>
#include <vector>

#include "cbf_teleop/core/angles.h"
#include "cbf_teleop/core/attitude_map.h"
#include "cbf_teleop/core/enum_names.h"

namespace cbf_teleop {
namespace {

constexpr std::size_t kMaxScriptSegments = 100000;

}  // namespace

// ------------------------------------------------------------------------------------------
// Names.

bool parsePilotProfile(const std::string& name, PilotProfile* profile) {
  return parseEnumName(name,
                       {PilotProfile::kWallPusher, PilotProfile::kNovice, PilotProfile::kCircler,
                        PilotProfile::kRammer, PilotProfile::kExpert, PilotProfile::kBangBang,
                        PilotProfile::kTrimmingExpert, PilotProfile::kYawingSlammer,
                        PilotProfile::kWallScript, PilotProfile::kScript},
                       profile);
}

const char* toString(PilotProfile profile) {
  switch (profile) {
    case PilotProfile::kWallPusher:
      return "wall_pusher";
    case PilotProfile::kNovice:
      return "novice";
    case PilotProfile::kCircler:
      return "circler";
    case PilotProfile::kRammer:
      return "rammer";
    case PilotProfile::kExpert:
      return "expert";
    case PilotProfile::kBangBang:
      return "bang_bang";
    case PilotProfile::kTrimmingExpert:
      return "trimming_expert";
    case PilotProfile::kYawingSlammer:
      return "yawing_slammer";
    case PilotProfile::kWallScript:
      return "wall_script";
    case PilotProfile::kScript:
      return "script";
  }
  return "unknown";
}

bool usesScript(PilotProfile profile) {
  return profile == PilotProfile::kScript || profile == PilotProfile::kWallScript;
}

bool parsePilotSceneKind(const std::string& name, PilotSceneKind* kind) {
  return parseEnumName(
      name, {PilotSceneKind::kBox, PilotSceneKind::kTube, PilotSceneKind::kObstacle}, kind);
}

const char* toString(PilotSceneKind kind) {
  switch (kind) {
    case PilotSceneKind::kBox:
      return "box";
    case PilotSceneKind::kTube:
      return "tube";
    case PilotSceneKind::kObstacle:
      return "obstacle";
  }
  return "unknown";
}

// ------------------------------------------------------------------------------------------
// Parameters.

PilotScene paperPilotScene(PilotSceneKind kind) {
  PilotScene s;
  s.kind = kind;
  s.box_min_m = Eigen::Vector3d(-1.0, -1.0, 0.6);
  s.box_max_m = Eigen::Vector3d(1.0, 1.0, 1.0);
  s.tube_center_xy_m = Eigen::Vector2d::Zero();
  s.tube_inner_radius_m = 0.6;
  s.tube_outer_radius_m = 0.8;
  s.obstacle_center_m = Eigen::Vector3d(0.0, 0.0, 0.4);
  s.obstacle_half_extents_m = Eigen::Vector3d(0.1, 0.2, 0.4);
  s.obstacle_clearance_m = 0.25;
  return s;
}

PilotParams crazyfliePilotParams(PilotProfile profile, const PilotScene& scene,
                                 std::uint64_t seed) {
  PilotParams p;
  p.profile = profile;
  p.seed = seed;
  p.rate_hz = 50.0;
  p.stick_resolution = 1.0 / 32767.0;
  p.max_tilt_rad = 30.0 * kPi / 180.0;
  p.max_yaw_rate_radps = 200.0 * kPi / 180.0;
  p.thrust_pwm_max = 60000.0;
  p.mass_kg = 0.033;
  p.thrust_map = crazyflie2ThrustMap();
  p.hover_error_fraction = 0.03;
  p.reaction_time_s = 0.2;
  p.scene = scene;
  p.flight_height_m = 0.8;
  p.duration_s = 120.0;
  return p;
}

std::vector<std::string> PilotParams::validate() const {
  std::vector<std::string> e;
  auto inRange = [](double x, double lo, double hi) {
    return std::isfinite(x) && x > lo && x <= hi;
  };
  if (!inRange(rate_hz, 0.0, 1000.0)) e.emplace_back("rate_hz: must be in (0, 1000]");
  if (!inRange(stick_resolution, 0.0, 0.1)) {
    e.emplace_back("stick_resolution: must be in (0, 0.1]");
  }
  if (!inRange(max_tilt_rad, 0.0, 60.0 * kPi / 180.0)) {
    e.emplace_back("max_tilt_rad: must be in (0, 60 deg]");
  }
  if (!inRange(max_yaw_rate_radps, 0.0, 2.0 * kPi)) {
    e.emplace_back("max_yaw_rate_radps: must be in (0, 2 pi]");
  }
  if (!(std::isfinite(mass_kg) && mass_kg > 0.0)) e.emplace_back("mass_kg: must be > 0");
  const std::vector<std::string> map_errors = thrust_map.validate();
  for (const std::string& m : map_errors) e.push_back("thrust_map." + m);
  const bool map_ok = map_errors.empty();
  if (!(std::isfinite(thrust_pwm_max) && thrust_pwm_max > 0.0 &&
        (!map_ok || thrust_pwm_max <= thrust_map.pwm_max))) {
    e.emplace_back("thrust_pwm_max: must be in (0, thrust_map.pwm_max]");
  } else if (map_ok && std::isfinite(mass_kg) && mass_kg > 0.0 &&
             !(pwmToThrust(thrust_map, thrust_pwm_max) > mass_kg * kGravity_mps2 * 1.05)) {
    e.emplace_back("thrust_pwm_max: must give at least 1.05 x the hover thrust mass_kg * g");
  }
  if (!(std::isfinite(hover_error_fraction) && hover_error_fraction >= 0.0 &&
        hover_error_fraction <= 0.2)) {
    e.emplace_back("hover_error_fraction: must be in [0, 0.2]");
  }
  if (!(std::isfinite(reaction_time_s) && reaction_time_s >= 0.0 && reaction_time_s <= 0.5)) {
    e.emplace_back("reaction_time_s: must be in [0, 0.5]");
  } else if (std::isfinite(rate_hz) && rate_hz > 0.0 &&
             !(1.5 * reaction_time_s * rate_hz < kPilotHistorySize - 1)) {
    e.emplace_back("reaction_time_s: 1.5 * reaction_time_s * rate_hz must be below 127 samples");
  }
  if (usesScript(profile)) {
    if (script.empty() || script.size() > kMaxScriptSegments) {
      e.emplace_back("script: the script and wall_script profiles need 1 to 100000 segments");
    }
    for (std::size_t i = 0; i < script.size() && i < kMaxScriptSegments; ++i) {
      for (const std::string& m : script[i].validate()) {
        e.push_back("script[" + std::to_string(i) + "]." + m);
      }
    }
  }
  if (!(duration_s >= kPilotFlightStart_s)) {  // +inf passes, NaN fails.
    e.emplace_back("duration_s: must be at least 5.5 s (the end of the takeoff), or +inf");
  }

  // Scene.
  const PilotScene& s = scene;
  const bool box_finite = s.box_min_m.allFinite() && s.box_max_m.allFinite();
  const bool box_ok = box_finite && (s.box_max_m - s.box_min_m).minCoeff() > 0.0;
  if (!box_ok) e.emplace_back("scene.box_max_m: must be finite and above box_min_m on every axis");
  if (s.kind == PilotSceneKind::kTube) {
    if (!s.tube_center_xy_m.allFinite()) e.emplace_back("scene.tube_center_xy_m: must be finite");
    if (!(std::isfinite(s.tube_inner_radius_m) && s.tube_inner_radius_m > 0.0 &&
          std::isfinite(s.tube_outer_radius_m) && s.tube_outer_radius_m > s.tube_inner_radius_m)) {
      e.emplace_back("scene.tube_outer_radius_m: must be finite and > tube_inner_radius_m > 0");
    }
  }
  if (s.kind == PilotSceneKind::kObstacle) {
    const bool centre_ok = s.obstacle_center_m.allFinite();
    const bool half_ok =
        s.obstacle_half_extents_m.allFinite() && s.obstacle_half_extents_m.minCoeff() > 0.0;
    const bool clear_ok = std::isfinite(s.obstacle_clearance_m) && s.obstacle_clearance_m >= 0.0;
    if (!centre_ok) e.emplace_back("scene.obstacle_center_m: must be finite");
    if (!half_ok) e.emplace_back("scene.obstacle_half_extents_m: must be finite and > 0");
    if (!clear_ok) e.emplace_back("scene.obstacle_clearance_m: must be finite and >= 0");
    if (box_ok && centre_ok && half_ok && clear_ok) {
      const Eigen::Vector2d c = s.obstacle_center_m.head<2>();
      const Eigen::Vector2d grown =
          s.obstacle_half_extents_m.head<2>() + Eigen::Vector2d::Constant(s.obstacle_clearance_m);
      if (!((c - grown - s.box_min_m.head<2>()).minCoeff() > 0.0 &&
            (s.box_max_m.head<2>() - c - grown).minCoeff() > 0.0)) {
        e.emplace_back(
            "scene.obstacle_half_extents_m: the obstacle grown by its clearance must leave a gap "
            "to every x and y wall of the box");
      }
    }
  }
  if (!(box_ok && std::isfinite(flight_height_m) && flight_height_m > s.box_min_m.z() &&
        flight_height_m < s.box_max_m.z())) {
    e.emplace_back("flight_height_m: must be inside (scene.box_min_m.z, scene.box_max_m.z)");
  }
  return e;
}

}  // namespace cbf_teleop
