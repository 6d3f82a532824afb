#!/usr/bin/env python3
"""Measures rectifier_node's pose → command latency and CPU use (a benchmark, not a test).

Start the node with `roslaunch cbf_teleop rectifier.launch` and `node/trigger: pose`, e.g.
  rosparam set /rectifier_node/node/trigger pose   (before it starts), then run
  python3 bench/node_latency.py 100 20     # pose rate [Hz], seconds
Each pose is stamped when published; the node fuses it and publishes cmd_vel and ~status at
once; the status carries the stamp of the pose it used, so receive time − pose stamp is the
latency from a pose leaving the mocap driver to the command it causes leaving the node
(plus one hop of ROS transport, which the crazyflie_server would see too)."""
import subprocess
import sys
import threading
import time

import rospy
from cbf_teleop.msg import RectifierStatus
from geometry_msgs.msg import PoseStamped
from sensor_msgs.msg import Joy


def main():
    rate_hz = float(sys.argv[1]) if len(sys.argv) > 1 else 100.0
    seconds = float(sys.argv[2]) if len(sys.argv) > 2 else 20.0
    rospy.init_node("node_latency", anonymous=True)
    latencies = []
    seen = set()

    def on_status(msg):
        now = rospy.Time.now()
        if msg.pose_stamp.to_nsec() in seen:
            return
        seen.add(msg.pose_stamp.to_nsec())
        latencies.append((now - msg.pose_stamp).to_sec())

    rospy.Subscriber("rectifier_node/status", RectifierStatus, on_status, tcp_nodelay=True)
    pose_pub = rospy.Publisher("pose", PoseStamped, queue_size=10, tcp_nodelay=True)
    joy_pub = rospy.Publisher("joy", Joy, queue_size=1)
    time.sleep(1.0)
    pid = subprocess.run(["pgrep", "-f", "cbf_teleop/rectifier_node"], stdout=subprocess.PIPE,
                         text=True).stdout.split()
    cpu_start = None
    if pid:
        cpu_start = sum(int(v) for v in open("/proc/%s/stat" % pid[0]).read().split()[13:15])
    t_start = time.time()
    period = 1.0 / rate_hz
    next_t = time.time()
    k = 0
    while time.time() - t_start < seconds and not rospy.is_shutdown():
        pose = PoseStamped()
        pose.header.stamp = rospy.Time.now()
        pose.header.frame_id = "world"
        pose.pose.position.z = 0.8
        pose.pose.orientation.w = 1.0
        pose_pub.publish(pose)
        if k % 5 == 0:
            joy = Joy()
            joy.header.stamp = rospy.Time.now()
            joy.axes = [0.0, -1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
            joy.buttons = [0] * 11
            joy_pub.publish(joy)
        k += 1
        next_t += period
        time.sleep(max(0.0, next_t - time.time()))
    wall = time.time() - t_start
    time.sleep(0.5)
    lat = sorted(latencies)
    if not lat:
        print("no status received")
        return 1
    median = lat[len(lat) // 2] * 1e3
    p99 = lat[min(len(lat) - 1, int(0.99 * len(lat)))] * 1e3
    print("pose rate %.0f Hz: %d samples, latency median %.3f ms, p99 %.3f ms" %
          (rate_hz, len(lat), median, p99))
    if cpu_start is not None:
        cpu_end = sum(int(v) for v in open("/proc/%s/stat" % pid[0]).read().split()[13:15])
        ticks = float(subprocess.run(["getconf", "CLK_TCK"], stdout=subprocess.PIPE,
                                     text=True).stdout)
        print("rectifier_node CPU: %.1f %% of one core" % (100.0 * (cpu_end - cpu_start) / ticks / wall))
    return 0


if __name__ == "__main__":
    sys.exit(main())
