// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
#pragma once

#include <cbf_teleop/RectifierStatus.h>
#include <geometry_msgs/Twist.h>
#include <ros/ros.h>
#include <sensor_msgs/Joy.h>
#include <std_srvs/Trigger.h>
#include <tf2_ros/transform_broadcaster.h>

#include <memory>
#include <string>
#include <vector>

#include "cbf_teleop/analysis/flight_monitor.h"
#include "cbf_teleop/sim/quadrotor_sim.h"
#include "cbf_teleop/wrapper/sim/config/sim_node_config.h"

namespace cbf_teleop {
namespace wrapper {

/// The simulated Crazyflie behind crazyflie_ros' interface: reads `cmd_vel` (crazyflie_ros
/// convention), publishes mocap-like `pose` and the world → vehicle tf, the exact state on
/// `ground_truth` (nav_msgs/Odometry) and `~status` (SimStatus). Listens to the rectifier's
/// status to print the flight summary at the end. `~reset` (std_srvs/Trigger) puts the vehicle
/// back on the floor at its start, motors off and thrust locked, crash cleared (someone
/// carrying it back between flights); time runs on.
class SimNode {
 public:
  SimNode(ros::NodeHandle nh, ros::NodeHandle pnh, const SimNodeConfig& config);

  /// Runs the node until shutdown: ros::spin(), or the lock-step loop (SimNodeConfig::lockstep).
  void spin();

 private:
  void commandCallback(const geometry_msgs::Twist::ConstPtr& msg);
  void statusCallback(const cbf_teleop::RectifierStatus::ConstPtr& msg);
  void timerCallback(const ros::TimerEvent& event);
  /// Advances the model to t_s after origin_ and publishes what is due; returns the poses sent.
  int advance(double t_s);
  void spinLockstep();
  /// Lock-step: handles callbacks until done() (true) or the wall timeout (false, and a warning
  /// about `what`).
  template <typename Done>
  bool waitFor(Done done, double t_s, const char* what);
  void joyCallback(const sensor_msgs::Joy::ConstPtr& msg);
  bool resetCallback(std_srvs::Trigger::Request& request, std_srvs::Trigger::Response& response);
  void finish();

  SimNodeConfig config_;
  ros::NodeHandle nh_;
  ros::NodeHandle pnh_;
  ros::Subscriber cmd_sub_;
  ros::Subscriber status_sub_;
  ros::Subscriber joy_sub_;  ///< Lock-step only.
  ros::Publisher pose_pub_;
  ros::Publisher truth_pub_;
  ros::Publisher status_pub_;
  ros::Publisher clock_pub_;
  ros::ServiceServer reset_srv_;
  tf2_ros::TransformBroadcaster tf_;
  ros::Timer timer_;
  QuadrotorSim sim_;
  FlightMonitor monitor_;
  ros::Time origin_;
  bool has_command_ = false;
  CrazyflieCommand command_;
  double command_time_s_ = 0.0;
  double current_t_s_ = 0.0;  ///< Simulated time of the last advance() [s after origin_].
  bool crash_logged_ = false;
  bool finished_ = false;
  double last_status_s_ = -1.0;
  std::uint32_t rectifier_poses_fused_ = 0;  ///< From the newest rectifier status.
  bool joy_heard_ = false;        ///< Lock-step: a `joy` since start or since the last time-out.
  bool rectifier_heard_ = false;  ///< Lock-step: a status since start or the last time-out.
  double joy_stamp_s_ = 0.0;      ///< Newest `joy` stamp [s after origin_].
  long lockstep_timeouts_ = 0;
};

}  // namespace wrapper
}  // namespace cbf_teleop
