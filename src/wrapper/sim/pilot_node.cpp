// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
#include "cbf_teleop/wrapper/sim/pilot_node.h"

#include <sensor_msgs/Joy.h>

#include <cmath>
#include <limits>

#include "cbf_teleop/wrapper/flight/config.h"
#include "cbf_teleop/wrapper/flight/conversions.h"
#include "cbf_teleop/wrapper/flight/yaml_reader.h"
#include "cbf_teleop/wrapper/sim/closed_loop_config.h"

namespace cbf_teleop {
namespace wrapper {

std::vector<std::string> loadPilotNodeConfig(const YAML::Node& root, PilotNodeConfig* out) {
  std::vector<std::string> errors;
  YamlReader top(root, "", &errors);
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
  for (const std::string& e : config.joystick.validate()) errors.push_back("joystick." + e);
  for (const std::string& e : config.pilot.validate()) errors.push_back("pilot: " + e);
  if (errors.empty() && out != nullptr) *out = std::move(config);
  return errors;
}

PilotNode::PilotNode(ros::NodeHandle nh, const PilotNodeConfig& config)
    : config_(config), nh_(nh), pilot_(config.pilot) {
  truth_sub_ = nh_.subscribe("ground_truth", 1, &PilotNode::truthCallback, this);
  status_sub_ = nh_.subscribe("rectifier_status", 10, &PilotNode::statusCallback, this);
  joy_pub_ = nh_.advertise<sensor_msgs::Joy>("joy", 1);
  timer_ =
      nh_.createTimer(ros::Duration(1.0 / config_.pilot.rate_hz), &PilotNode::timerCallback, this);
  ROS_INFO("pilot_node: %s pilot, seed %llu, %.0f Hz gamepad", toString(config_.pilot.profile),
           static_cast<unsigned long long>(config_.pilot.seed), config_.pilot.rate_hz);
}

void PilotNode::truthCallback(const nav_msgs::Odometry::ConstPtr& msg) {
  const Eigen::Quaterniond q = toEigen(msg->pose.pose.orientation);
  const Eigen::Vector3d v_body(msg->twist.twist.linear.x, msg->twist.twist.linear.y,
                               msg->twist.twist.linear.z);
  seen_ = observeVehicle(toEigen(msg->pose.pose.position), q * v_body, q);
  has_seen_ = true;
}

void PilotNode::statusCallback(const cbf_teleop::RectifierStatus::ConstPtr& msg) {
  if (rectifier_ready_) return;
  if (msg->mode == cbf_teleop::RectifierStatus::MODE_DISARMED && msg->estimator_initialized &&
      msg->joy_received > 0) {
    rectifier_ready_ = true;
    ROS_INFO("pilot_node: the rectifier is ready to arm; starting the script");
  }
}

void PilotNode::timerCallback(const ros::TimerEvent&) {
  if (!has_seen_) return;  // the pilot waits until the vehicle is on the mocap
  const ros::Time now = ros::Time::now();
  if (!rectifier_ready_) {
    ROS_INFO_ONCE(
        "pilot_node: gamepad at rest until rectifier_status says DISARMED with a pose "
        "and this gamepad");
    publish(CrazyflieCommand{}, false, false, false, now);
    return;
  }
  if (origin_.isZero()) origin_ = now;
  const PilotOutput out = pilot_.update((now - origin_).toSec(), seen_);
  if (out.phase != last_phase_) {
    ROS_INFO("pilot_node: %s", toString(out.phase));
    last_phase_ = out.phase;
  }
  publish(out.command, out.arm, out.disarm, out.emergency, now);
}

void PilotNode::publish(const CrazyflieCommand& command, bool arm, bool disarm, bool emergency,
                        const ros::Time& stamp) {
  sensor_msgs::Joy joy;
  joy.header.stamp = stamp;
  joy.axes.assign(config_.joystick.requiredAxes(), 0.0f);
  joy.buttons.assign(config_.joystick.requiredButtons(), 0);
  encodeJoystick(config_.joystick, command, arm, disarm, emergency, joy.axes.data(),
                 static_cast<int>(joy.axes.size()), joy.buttons.data(),
                 static_cast<int>(joy.buttons.size()));
  joy_pub_.publish(joy);
}

}  // namespace wrapper
}  // namespace cbf_teleop
