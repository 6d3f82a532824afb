// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
#include "cbf_teleop/wrapper/sim/config/pilot_node_config.h"

#include <algorithm>
#include <limits>

#include "cbf_teleop/wrapper/flight/config/joystick_config.h"
#include "cbf_teleop/wrapper/flight/config/rectifier_config.h"
#include "cbf_teleop/wrapper/flight/config/yaml_reader.h"
#include "cbf_teleop/wrapper/sim/config/harness_yaml.h"

namespace cbf_teleop {
namespace wrapper {

std::vector<std::string> PilotNodeConfig::validate() const {
  std::vector<std::string> errors;
  appendPrefixed("joystick.", joystick.validate(), &errors);
  // PilotParams names its fields, not the file's keys.
  appendPrefixed("pilot: ", pilot.validate(), &errors);
  return errors;
}

std::vector<std::string> loadPilotNodeConfig(const YAML::Node& root, PilotNodeConfig* out,
                                             KeyLog* log) {
  std::vector<std::string> errors;
  YamlReader top(root, "", &errors, log);
  YamlReader p = top.child("pilot");
  const std::string profile_name = p.text("profile");
  PilotProfile profile = PilotProfile::kExpert;
  if (!parsePilotProfile(profile_name, &profile)) {
    p.fail("profile",
           "must be wall_pusher, novice, circler, rammer, expert, bang_bang, trimming_expert, "
           "yawing_slammer or script (got '" +
               profile_name + "')");
  }
  const std::uint64_t seed = static_cast<std::uint64_t>(p.integer("seed"));
  const double duration_s = p.number("duration_s", std::numeric_limits<double>::infinity());
  // A stick script (profile script), e.g. the falsifier's worst flight: falsify --out FILE.
  const std::vector<StickSegment> script =
      p.has("script") ? readStickScript(p, "script") : std::vector<StickSegment>();
  p.rejectUnknownKeys();

  // The scene the pilot aims at, from the scenario's constraints.
  YamlReader scenario = top.child("scenario");
  const std::string name = scenario.text("name");
  scenario.optionalChild("poles");
  PilotSceneKind kind = PilotSceneKind::kBox;
  if (!parsePilotSceneKind(name, &kind)) {
    scenario.fail("name",
                  "pilot_node knows the scenes box, tube and obstacle (got '" + name + "')");
  }
  PilotScene scene = paperPilotScene(kind);
  for (const ConstraintSpec& spec : readConstraints(scenario)) {
    if (const auto* b = std::get_if<BoxSpec>(&spec)) {
      scene.box_min_m = b->min_m;
      scene.box_max_m = b->max_m;
    } else if (const auto* t = std::get_if<TubeSpec>(&spec)) {
      scene.tube_center_xy_m = t->center_xy_m;
      scene.tube_inner_radius_m = t->inner_radius_m;
      scene.tube_outer_radius_m = t->outer_radius_m;
      scene.box_min_m.z() = t->z_min_m;
      scene.box_max_m.z() = t->z_max_m;
    } else if (const auto* o = std::get_if<SuperEllipsoidSpec>(&spec)) {
      scene.obstacle_center_m = o->center_m;
      scene.obstacle_half_extents_m = o->half_extents_m;
      scene.obstacle_clearance_m = o->clearance_m;
    }
  }
  PilotNodeConfig config;
  config.pilot = crazyfliePilotParams(profile, scene, seed);
  config.pilot.duration_s = duration_s;
  config.pilot.script = script;

  YamlReader vehicle = top.child("vehicle");
  config.pilot.mass_kg = vehicle.number("mass_kg");
  vehicle.number("max_tilt_deg");
  config.pilot.thrust_map = readThrustMap(vehicle.child("thrust_map"));

  config.joystick = readJoystickMapping(top.child("joystick"));
  // Full stick on the gamepad is full stick for the pilot.
  config.pilot.max_tilt_rad = std::min(config.joystick.max_roll_rad, config.joystick.max_pitch_rad);
  config.pilot.max_yaw_rate_radps = config.joystick.max_yaw_rate_radps;
  config.pilot.thrust_pwm_max = config.joystick.thrust_pwm_max;
  return acceptIfValid(std::move(config), std::move(errors), out);
}

}  // namespace wrapper
}  // namespace cbf_teleop
