// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
#pragma once

#include <cbf_teleop/RectifierStatus.h>
#include <geometry_msgs/Twist.h>
#include <ros/ros.h>
#include <tf2_ros/transform_broadcaster.h>
#include <yaml-cpp/yaml.h>

#include <memory>
#include <string>
#include <vector>

#include "cbf_teleop/core/flight_monitor.h"
#include "cbf_teleop/core/quadrotor_sim.h"

namespace cbf_teleop {
namespace wrapper {

/// quadrotor_sim_node's settings (config/sim.yaml plus the scenario and the start pose).
struct SimNodeConfig {
  QuadrotorSimParams sim;
  double physics_rate_hz = 0.0;
  bool stamp_with_delivery_time = true;
  std::string world_frame;
  std::string vehicle_frame;
  Eigen::Vector3d start_m = Eigen::Vector3d::Zero();
  double start_yaw_rad = 0.0;
  double duration_s = 0.0;
  std::string summary_file;
  std::vector<NamedBarrier> barriers;  ///< The scenario's, for the summary (ground truth).
};

/// Loads `sim:`, `start_m`, `start_yaw_deg` and `scenario:` (whose super-ellipsoids become the
/// physical obstacle boxes of their half extents); every error as "key: rule".
std::vector<std::string> loadSimNodeConfig(const YAML::Node& root, SimNodeConfig* out);

/// The simulated Crazyflie behind crazyflie_ros' interface: reads `cmd_vel` (crazyflie_ros
/// convention), publishes mocap-like `pose` and the world → vehicle tf, the exact state on
/// `ground_truth` (nav_msgs/Odometry) and `~status` (SimStatus). Listens to the rectifier's
/// status to print the flight summary at the end.
class SimNode {
 public:
  SimNode(ros::NodeHandle nh, ros::NodeHandle pnh, const SimNodeConfig& config);

 private:
  void commandCallback(const geometry_msgs::Twist::ConstPtr& msg);
  void statusCallback(const cbf_teleop::RectifierStatus::ConstPtr& msg);
  void timerCallback(const ros::TimerEvent& event);
  void finish();

  SimNodeConfig config_;
  ros::NodeHandle nh_;
  ros::NodeHandle pnh_;
  ros::Subscriber cmd_sub_;
  ros::Subscriber status_sub_;
  ros::Publisher pose_pub_;
  ros::Publisher truth_pub_;
  ros::Publisher status_pub_;
  tf2_ros::TransformBroadcaster tf_;
  ros::Timer timer_;
  QuadrotorSim sim_;
  FlightMonitor monitor_;
  ros::Time origin_;
  bool has_command_ = false;
  CrazyflieCommand command_;
  double command_time_s_ = 0.0;
  bool crash_logged_ = false;
  bool finished_ = false;
  double last_status_s_ = -1.0;
};

}  // namespace wrapper
}  // namespace cbf_teleop
