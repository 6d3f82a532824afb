// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
#include "cbf_teleop/wrapper/replay/identification_bag.h"

#include <geometry_msgs/PoseStamped.h>
#include <geometry_msgs/Twist.h>
#include <rosbag/bag.h>
#include <rosbag/view.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "cbf_teleop/core/angles.h"
#include "cbf_teleop/wrapper/flight/conversions.h"
#include "cbf_teleop/wrapper/replay/bag_structure.h"
#include "cbf_teleop/wrapper/replay/checked_message.h"
#include "cbf_teleop/wrapper/replay/replay_bag.h"

namespace cbf_teleop {
namespace wrapper {

bool readIdentificationBag(const std::string& bag_path, const IdentificationBagOptions& options,
                           std::vector<TimedPose>* poses, std::vector<TimedCommand>* commands,
                           std::string* error) {
  poses->clear();
  commands->clear();
  std::string why;
  if (!isRegularFile(bag_path, &why) || !bagStructureIsSound(bag_path, &why)) {
    *error = bag_path + ": not a readable bag: " + why;
    return false;
  }
  rosbag::Bag bag;
  try {
    bag.open(bag_path, rosbag::bagmode::Read);
    rosbag::View view(bag, rosbag::TopicQuery({options.pose_topic, options.cmd_topic}));
    MessageBytesCheck<geometry_msgs::PoseStamped> pose_bytes;
    MessageBytesCheck<geometry_msgs::Twist> cmd_bytes;
    for (const rosbag::MessageInstance& m : view) {
      const bool is_pose = m.getTopic() == options.pose_topic;
      if (!(is_pose ? pose_bytes.fits(m, &why) : cmd_bytes.fits(m, &why))) {
        *error = bag_path + ": a message on " + m.getTopic() + " does not fit its type: " + why;
        return false;
      }
      if (is_pose) {
        const auto msg = m.instantiate<geometry_msgs::PoseStamped>();
        if (!msg) {
          *error = options.pose_topic + ": not a geometry_msgs/PoseStamped";
          return false;
        }
        poses->push_back(TimedPose{msg->header.stamp.toSec() - options.pose_latency_s,
                                   toEigen(msg->pose.position), toEigen(msg->pose.orientation)});
      } else {
        const auto msg = m.instantiate<geometry_msgs::Twist>();
        if (!msg) {
          *error = options.cmd_topic + ": not a geometry_msgs/Twist";
          return false;
        }
        commands->push_back(TimedCommand{m.getTime().toSec(), fromTwist(*msg)});
      }
    }
  } catch (const rosbag::BagException& e) {
    *error = bag_path + ": " + e.what();
    return false;
  } catch (const ros::Exception& e) {
    *error = bag_path + ": unreadable (" + e.what() + ")";
    return false;
  }
  if (poses->empty()) {
    *error = bag_path + ": no messages on " + options.pose_topic;
    return false;
  }
  if (commands->empty()) {
    *error = bag_path + ": no messages on " + options.cmd_topic;
    return false;
  }
  auto by_time = [](const auto& a, const auto& b) { return a.t_s < b.t_s; };
  std::stable_sort(poses->begin(), poses->end(), by_time);
  std::stable_sort(commands->begin(), commands->end(), by_time);
  return true;
}

std::string vehicleFileLines(const HoverFit& hover, const AttitudeFit& attitude,
                             const IdentificationParams& params) {
  char line[320];
  std::string out = "vehicle:\n";
  if (hover.ok) {
    std::snprintf(line, sizeof(line),
                  "  mass_kg: %.4f  # effective, from %.1f s of hover at %.0f PWM (was %.4f)\n",
                  hover.mass_kg, hover.duration_s, hover.mean_pwm, params.configured_mass_kg);
    out += line;
    const ThrustMapParams& m = params.thrust_map;
    std::snprintf(line, sizeof(line),
                  "  # or keep mass_kg and scale eq. (13) by %.4f:\n"
                  "  # thrust_map: {c2_n_per_pwm2: %.6e, c1_n_per_pwm: %.6e, c0_n: %.6e}\n",
                  hover.thrust_scale, m.c2_n_per_pwm2 * hover.thrust_scale,
                  m.c1_n_per_pwm * hover.thrust_scale, m.c0_n * hover.thrust_scale);
    out += line;
  } else {
    out += "  # mass_kg: not identified: " + hover.message + "\n";
  }
  if (attitude.ok) {
    std::snprintf(line, sizeof(line),
                  "  attitude_time_constant_s: %.3f  # first-order fit of roll/pitch, rms %.2f "
                  "deg over %.1f s\n"
                  "  # at zero command the vehicle held roll %.2f deg, pitch %.2f deg (a mocap "
                  "body or frame that is not level)\n",
                  attitude.time_constant_s, attitude.rms_error_rad * kRadToDeg, attitude.duration_s,
                  attitude.roll_offset_rad * kRadToDeg, attitude.pitch_offset_rad * kRadToDeg);
    out += line;
  } else {
    out += "  # attitude_time_constant_s: not identified: " + attitude.message + "\n";
  }
  return out;
}

}  // namespace wrapper
}  // namespace cbf_teleop
