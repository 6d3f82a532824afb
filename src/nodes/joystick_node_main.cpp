// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
// joystick_node: a gamepad through the Linux joystick API → sensor_msgs/Joy "joy", for machines
// without the `joy` package. Same axis conventions as `joy`. Parameters (private): dev, deadzone,
// autorepeat_rate_hz, reconnect_silence_s, dev_ff, rumble_max_rate_hz (JoystickNodeConfig,
// doc/parameters.md; the rectifier needs >= 20 Hz because it treats a silent gamepad as lost).
// Rumble: sensor_msgs/JoyFeedbackArray on joy/set_feedback, as the `joy` driver reads it (id 0
// the strong motor, others the weak), played as FF_RUMBLE for 1 s from each message, so a cue
// whose sender stops fades out by itself.
// If the device is missing or unplugged it says so once, reminds every 30 s, and keeps trying
// every 0.2 s; it publishes nothing meanwhile (the rectifier's joystick failsafe takes over and
// its status says the gamepad is stale). After losing an open device it stays silent for
// reconnect_silence_s before it opens one again: longer than any supervisor.joy_timeout_s the
// rectifier accepts (at most 2 s), so the rectifier always sees a replugged pad as a new
// gamepad, whose first message (the kernel reports held buttons at open) is a baseline and never
// an arm press: a Start held through a replug does not arm.
#include <fcntl.h>
#include <linux/joystick.h>
#include <poll.h>
#include <ros/ros.h>
#include <sensor_msgs/Joy.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <string>

#include "cbf_teleop/wrapper/flight/config/joystick_node_config.h"
#include "cbf_teleop/wrapper/flight/config/ros_params.h"
#include "cbf_teleop/wrapper/flight/force_feedback.h"
#include "cbf_teleop/wrapper/flight/joystick_reader.h"

namespace {

/// How long one feedback message makes the pad rumble [ms] (joy's effect length).
constexpr int kRumbleLengthMs = 1000;

}  // namespace

int main(int argc, char** argv) {
  ros::init(argc, argv, "joystick_node");
  ros::NodeHandle nh;
  ros::NodeHandle pnh("~");
  cbf_teleop::wrapper::JoystickNodeConfig config;
  if (!cbf_teleop::wrapper::loadOrReport(pnh, "joystick_node",
                                         cbf_teleop::wrapper::loadJoystickNodeConfig, &config)) {
    return 1;
  }
  const std::string& dev = config.dev;
  const double deadzone = config.deadzone, autorepeat_hz = config.autorepeat_rate_hz;
  const double reconnect_silence_s = config.reconnect_silence_s;
  const std::string& dev_ff = config.dev_ff;
  if (autorepeat_hz < 20.0) {
    ROS_WARN(
        "joystick_node: autorepeat_rate_hz %.1f < 20: rectifier_node will see the gamepad "
        "as lost while the sticks are still",
        autorepeat_hz);
  }
  ros::Publisher pub = nh.advertise<sensor_msgs::Joy>("joy", 1);
  cbf_teleop::wrapper::ForceFeedback feedback;
  cbf_teleop::wrapper::RumbleThrottle throttle(config.rumble_max_rate_hz);
  cbf_teleop::wrapper::RumbleLevels rumble;
  // The callback only stores; the loop applies (never more often than the throttle allows).
  ros::Subscriber feedback_sub = nh.subscribe<sensor_msgs::JoyFeedbackArray>(
      "joy/set_feedback", 10, [&](const sensor_msgs::JoyFeedbackArray::ConstPtr& msg) {
        if (cbf_teleop::wrapper::rumbleFromFeedback(*msg, rumble, &rumble)) {
          throttle.request(rumble);
        }
      });
  cbf_teleop::wrapper::JoystickState state;
  int fd = -1;
  bool open_failed = false;  // since the last successful open
  ros::WallTime last_reminder;
  ros::WallTime last_publish;
  ros::WallTime lost;  // when an open device was last lost
  while (ros::ok()) {
    if (fd < 0) {
      if (!lost.isZero() && (ros::WallTime::now() - lost).toSec() < reconnect_silence_s) {
        ros::WallDuration(0.05).sleep();
        ros::spinOnce();
        continue;
      }
      fd = open(dev.c_str(), O_RDONLY | O_NONBLOCK);
      if (fd < 0) {
        const ros::WallTime now = ros::WallTime::now();
        if (!open_failed) {
          ROS_ERROR("joystick_node: cannot open %s: %s; retrying every 0.2 s", dev.c_str(),
                    std::strerror(errno));
          open_failed = true;
          last_reminder = now;
        } else if ((now - last_reminder).toSec() >= 30.0) {
          ROS_WARN("joystick_node: still cannot open %s: %s", dev.c_str(), std::strerror(errno));
          last_reminder = now;
        }
        ros::WallDuration(0.2).sleep();
        continue;
      }
      open_failed = false;
      ROS_INFO("joystick_node: reading %s", dev.c_str());
      state = cbf_teleop::wrapper::JoystickState();
      if (dev_ff != "none") {
        const std::string ff = dev_ff.empty() ? cbf_teleop::wrapper::eventDeviceOf(dev) : dev_ff;
        std::string error = "no event device found beside " + dev;
        if (!ff.empty() && feedback.open(ff, &error)) {
          ROS_INFO("joystick_node: rumble on %s", ff.c_str());
        } else {
          ROS_WARN("joystick_node: no rumble: %s", error.c_str());
        }
      }
    }
    pollfd p{fd, POLLIN, 0};
    const int timeout_ms = autorepeat_hz > 0.0 ? static_cast<int>(1000.0 / autorepeat_hz) : 100;
    const int ready = poll(&p, 1, timeout_ms);
    bool changed = false;
    if (ready > 0) {
      js_event e;
      ssize_t n;
      while ((n = read(fd, &e, sizeof(e))) == sizeof(e)) {
        changed |= cbf_teleop::wrapper::applyJoystickEvent(e.type & ~JS_EVENT_INIT, e.number,
                                                           e.value, deadzone, &state);
      }
      // An unplugged device fails the read (ENODEV); a device that ends (a pipe standing in
      // for it) reads 0 bytes: both are a lost gamepad.
      if ((n < 0 && errno != EAGAIN) || n == 0) {
        ROS_ERROR("joystick_node: %s: %s; silent for %.1f s, then reopening", dev.c_str(),
                  n == 0 ? "device closed" : std::strerror(errno), reconnect_silence_s);
        close(fd);
        fd = -1;
        feedback.close();
        lost = ros::WallTime::now();
        continue;
      }
    }
    const ros::WallTime now = ros::WallTime::now();
    const bool repeat = autorepeat_hz > 0.0 && (now - last_publish).toSec() >= 1.0 / autorepeat_hz;
    if ((changed || repeat) && !state.axes.empty()) {
      sensor_msgs::Joy msg;
      msg.header.stamp = ros::Time::now();
      msg.axes = state.axes;
      msg.buttons = state.buttons;
      pub.publish(msg);
      last_publish = now;
    }
    ros::spinOnce();
    cbf_teleop::wrapper::RumbleLevels levels;
    if (feedback.isOpen() && throttle.due(ros::WallTime::now().toSec(), &levels)) {
      std::string error;
      if (!feedback.play(levels, kRumbleLengthMs, &error)) {
        ROS_WARN_THROTTLE(5.0, "joystick_node: rumble: %s", error.c_str());
      }
    }
  }
  feedback.close();
  if (fd >= 0) close(fd);
  return 0;
}
