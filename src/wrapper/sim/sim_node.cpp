// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
#include "cbf_teleop/wrapper/sim/sim_node.h"

#include <cbf_teleop/SimStatus.h>
#include <geometry_msgs/PoseStamped.h>
#include <geometry_msgs/TransformStamped.h>
#include <nav_msgs/Odometry.h>
#include <rosgraph_msgs/Clock.h>

#include <ros/callback_queue.h>

#include <cmath>
#include <cstdio>
#include <fstream>

#include "cbf_teleop/wrapper/flight/conversions.h"

namespace cbf_teleop {
namespace wrapper {

SimNode::SimNode(ros::NodeHandle nh, ros::NodeHandle pnh, const SimNodeConfig& config)
    : config_(config), nh_(nh), pnh_(pnh), sim_(config.sim), monitor_(config.barriers) {
  if (config_.lockstep && !ros::Time::isSimTime()) {
    ROS_WARN(
        "quadrotor_sim_node: sim/lockstep without /use_sim_time: the other nodes will not "
        "follow this node's /clock");
  }
  // Simulated time starts at 1 s (0 means "no time" to tf and to ros::Time users).
  origin_ = config_.lockstep ? ros::Time(1.0) : ros::Time::now();
  sim_.reset(config_.start_m, config_.start_yaw_rad, 0.0);
  const ros::TransportHints hints = ros::TransportHints().tcpNoDelay();
  cmd_sub_ = nh_.subscribe("cmd_vel", 10, &SimNode::commandCallback, this, hints);
  status_sub_ = nh_.subscribe("rectifier_status", 10, &SimNode::statusCallback, this, hints);
  pose_pub_ = nh_.advertise<geometry_msgs::PoseStamped>("pose", 10);
  truth_pub_ = nh_.advertise<nav_msgs::Odometry>("ground_truth", 10);
  status_pub_ = pnh_.advertise<cbf_teleop::SimStatus>("status", 1);
  reset_srv_ = pnh_.advertiseService("reset", &SimNode::resetCallback, this);
  if (config_.lockstep) {
    clock_pub_ = nh_.advertise<rosgraph_msgs::Clock>("/clock", 10);
    joy_sub_ = nh_.subscribe("joy", 10, &SimNode::joyCallback, this, hints);
  } else {
    timer_ = nh_.createTimer(ros::Duration(1.0 / config_.physics_rate_hz), &SimNode::timerCallback,
                             this);
  }
  ROS_INFO(
      "quadrotor_sim_node: Crazyflie at (%.2f, %.2f, %.2f) m, %zu obstacle(s), mocap %.0f Hz "
      "+ %.0f ms, seed %llu%s",
      config_.start_m.x(), config_.start_m.y(), config_.start_m.z(), config_.sim.obstacles.size(),
      config_.sim.mocap_rate_hz, 1e3 * config_.sim.mocap_latency_s,
      static_cast<unsigned long long>(config_.sim.seed),
      config_.lockstep ? ", lock-step on /clock" : "");
}

void SimNode::spin() {
  if (config_.lockstep) {
    spinLockstep();
  } else {
    ros::spin();
  }
}

void SimNode::spinLockstep() {
  const double dt = 1.0 / config_.physics_rate_hz;
  rosgraph_msgs::Clock clock;
  for (long k = 0; ros::ok() && !finished_; ++k) {
    const double t = static_cast<double>(k) * dt;
    clock.clock = origin_ + ros::Duration(t);
    clock_pub_.publish(clock);
    if (!joy_heard_ || !rectifier_heard_) {
      // Not everyone is up yet (or one went silent): real time, so that no node's start-up
      // falls behind a clock running fast without it.
      ros::WallDuration(dt).sleep();
      ros::getGlobalCallbackQueue()->callAvailable();
      advance(t);
      continue;
    }
    // The pilot sees this clock and answers within its gamepad period. A gamepad or rectifier
    // that timed out is not waited for again until it is heard again (real time until then).
    if (!waitFor([&] { return joy_stamp_s_ >= t - config_.lockstep_joy_lag_s; }, t, "joy")) {
      joy_heard_ = false;
    }
    const std::uint32_t fused_before = rectifier_poses_fused_;
    if (advance(t) > 0) {
      if (!waitFor([&] { return rectifier_poses_fused_ != fused_before; }, t, "rectifier status")) {
        rectifier_heard_ = false;
      }
    } else {
      ros::getGlobalCallbackQueue()->callAvailable();
    }
  }
}

template <typename Done>
bool SimNode::waitFor(Done done, double t_s, const char* what) {
  const ros::WallTime deadline =
      ros::WallTime::now() + ros::WallDuration(config_.lockstep_timeout_s);
  while (ros::ok() && !done()) {
    if (ros::WallTime::now() > deadline) {
      ++lockstep_timeouts_;
      ROS_WARN_THROTTLE(1.0,
                        "quadrotor_sim_node: lock-step: no %s for t = %.3f s within %.1f s of "
                        "wall time; advancing (%ld time-outs so far)",
                        what, t_s, config_.lockstep_timeout_s, lockstep_timeouts_);
      return false;
    }
    ros::getGlobalCallbackQueue()->callAvailable(ros::WallDuration(0.001));
  }
  return true;
}

void SimNode::joyCallback(const sensor_msgs::Joy::ConstPtr& msg) {
  joy_heard_ = true;
  joy_stamp_s_ = std::max(joy_stamp_s_, (msg->header.stamp - origin_).toSec());
}

bool SimNode::resetCallback(std_srvs::Trigger::Request&, std_srvs::Trigger::Response& response) {
  // Called from the loop's own callback queue: no step runs meanwhile.
  sim_.reset(config_.start_m, config_.start_yaw_rad, sim_.time());
  has_command_ = false;
  crash_logged_ = false;
  response.success = true;
  response.message = "on the floor at the start";
  return true;
}

void SimNode::commandCallback(const geometry_msgs::Twist::ConstPtr& msg) {
  command_ = fromTwist(*msg);
  command_time_s_ = config_.lockstep ? current_t_s_ : (ros::Time::now() - origin_).toSec();
  has_command_ = true;
}

void SimNode::statusCallback(const cbf_teleop::RectifierStatus::ConstPtr& msg) {
  rectifier_poses_fused_ = msg->poses_fused;
  rectifier_heard_ = true;
  if (msg->mode != cbf_teleop::RectifierStatus::MODE_ARMED) return;
  Expertise e;
  e.roll_rad2 = msg->expertise_roll_rad2;
  e.pitch_rad2 = msg->expertise_pitch_rad2;
  e.thrust_n2 = msg->expertise_thrust_n2;
  e.acceleration_m2ps4 = msg->expertise_acceleration_m2ps4;
  e.duration_s = msg->expertise_duration_s;
  const Eigen::Vector3d deviation(msg->u_hat.x - msg->u.x, msg->u_hat.y - msg->u.y,
                                  msg->u_hat.z - msg->u.z);
  monitor_.addRectifierStep(msg->overridden, msg->qp_status == "relaxed", deviation.norm(), e);
}

void SimNode::timerCallback(const ros::TimerEvent&) {
  if (!finished_) advance((ros::Time::now() - origin_).toSec());
}

int SimNode::advance(double t) {
  const ros::Time now = origin_ + ros::Duration(t);
  current_t_s_ = t;
  int poses = 0;
  if (has_command_) {
    sim_.setCommand(command_, std::max(command_time_s_, sim_.time()));
    has_command_ = false;
  }
  sim_.stepTo(t);

  MocapSample sample;
  while (sim_.popMocap(t, &sample)) {
    geometry_msgs::PoseStamped pose;
    const double stamp =
        config_.stamp_with_delivery_time ? sample.delivery_time_s : sample.sample_time_s;
    pose.header.stamp = origin_ + ros::Duration(stamp);
    pose.header.frame_id = config_.world_frame;
    pose.pose.position = toPoint(sample.position_m);
    pose.pose.orientation = toQuaternion(sample.orientation);
    pose_pub_.publish(pose);
    ++poses;
    geometry_msgs::TransformStamped tf;
    tf.header = pose.header;
    tf.child_frame_id = config_.vehicle_frame;
    tf.transform.translation = toVector3(sample.position_m);
    tf.transform.rotation = pose.pose.orientation;
    tf_.sendTransform(tf);

    const QuadrotorState& s = sim_.state();
    nav_msgs::Odometry odom;
    odom.header.stamp = origin_ + ros::Duration(s.time_s);
    odom.header.frame_id = config_.world_frame;
    odom.child_frame_id = config_.vehicle_frame;
    odom.pose.pose.position = toPoint(s.position_m);
    odom.pose.pose.orientation = toQuaternion(s.orientation);
    const Eigen::Vector3d v_body = s.orientation.conjugate() * s.velocity_mps;
    odom.twist.twist.linear = toVector3(v_body);
    odom.twist.twist.angular = toVector3(s.body_rate_radps);
    truth_pub_.publish(odom);
    monitor_.addTruth(s.time_s, s.position_m);
  }

  const CrashReport& crash = sim_.crash();
  if (crash.crashed && !crash_logged_) {
    crash_logged_ = true;
    char text[200];
    std::snprintf(text, sizeof(text), "%s at t = %.2f s, (%.2f, %.2f, %.2f) m, %.2f m/s",
                  crashReasonName(crash.reason), crash.time_s, crash.position_m.x(),
                  crash.position_m.y(), crash.position_m.z(), crash.speed_mps);
    monitor_.setCrash(text);
    ROS_ERROR("quadrotor_sim_node: CRASH: %s", text);
  }
  if (t - last_status_s_ >= 0.1) {
    last_status_s_ = t;
    cbf_teleop::SimStatus status;
    status.header.stamp = now;
    const QuadrotorState& s = sim_.state();
    status.thrust_locked = s.thrust_locked;
    status.motors_running = s.motors_running;
    status.crashed = crash.crashed;
    status.crash_reason = crash.crashed ? crashReasonName(crash.reason) : "";
    status.crash_time_s = crash.time_s;
    status.crash_speed_mps = crash.speed_mps;
    status.crash_position = toPoint(crash.position_m);
    status_pub_.publish(status);
  }
  if (config_.duration_s > 0.0 && t >= config_.duration_s) finish();
  return poses;
}

void SimNode::finish() {
  finished_ = true;
  if (lockstep_timeouts_ > 0) {
    ROS_WARN("quadrotor_sim_node: lock-step timed out %ld times (the loop was not lock-step then)",
             lockstep_timeouts_);
  }
  const std::string text = monitor_.summary().format();
  std::printf("\n==== cbf_teleop flight summary ====\n%s===================================\n",
              text.c_str());
  std::fflush(stdout);
  if (!config_.summary_file.empty()) {
    std::ofstream file(config_.summary_file);
    file << text;
    if (!file) ROS_ERROR("quadrotor_sim_node: cannot write %s", config_.summary_file.c_str());
  }
  ros::shutdown();
}

}  // namespace wrapper
}  // namespace cbf_teleop
