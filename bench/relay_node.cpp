// Copyright 2026 The cbf_teleop authors. BSD-3-Clause.
// bench_relay_node: the floor for bench/node_latency.py. Subscribes to `pose` and publishes a
// Twist on `cmd_vel` for every pose, with the transport options rectifier_node uses (TCP_NODELAY,
// queues of 10 and 1) and nothing else, so pose → cmd_vel through it is what roscpp costs.
#include <geometry_msgs/PoseStamped.h>
#include <geometry_msgs/Twist.h>
#include <ros/ros.h>

int main(int argc, char** argv) {
  ros::init(argc, argv, "relay_node");
  ros::NodeHandle nh;
  ros::Publisher cmd_pub = nh.advertise<geometry_msgs::Twist>("cmd_vel", 1);
  geometry_msgs::Twist twist;
  ros::Subscriber pose_sub = nh.subscribe<geometry_msgs::PoseStamped>(
      "pose", 10,
      [&](const geometry_msgs::PoseStamped::ConstPtr& pose) {
        twist.linear.z = pose->pose.position.z;
        cmd_pub.publish(twist);
      },
      ros::VoidConstPtr(), ros::TransportHints().tcpNoDelay());
  ros::spin();
  return 0;
}
