#!/usr/bin/env python3
"""Measures a node's pose → cmd_vel latency and CPU use (a benchmark, not a test).

  python3 bench/node_latency.py RATE_HZ SECONDS [--node rectifier|relay] [--status]

Publishes geometry_msgs/PoseStamped on `pose` at RATE_HZ (and, for rectifier_node, `joy` at
50 Hz: it arms the node and then holds the pitch stick forward towards the box's x_max wall,
0.05 m away, so the QP is active on every step) and listens to `cmd_vel`. The latency of a pose
is the time from publishing it to receiving the first cmd_vel after it (both wall clock, one
machine): what a Crazyflie driver would see, including two hops of ROS transport. With
trigger: timer a cmd_vel whose step started while the pose was on its way counts too, which
under-estimates by at most the transport time (~0.1 ms of a period of 10 ms). --status
subscribes to rectifier_node/status as `rosbag record` would (the node publishes its status
only to subscribers). CPU is user + system time of the node's process over the run (/proc),
in % of one core. bench/node_latency.sh runs the whole table."""
import argparse
import subprocess
import sys
import threading
import time
import xmlrpc.client

import rosgraph
import rospy
from cbf_teleop.msg import RectifierStatus
from geometry_msgs.msg import PoseStamped, Twist
from sensor_msgs.msg import Joy

NODE = {"rectifier": "/rectifier_node", "relay": "/relay_node"}
THRUST_AXIS, PITCH_AXIS, ARM_BUTTON = 1, 4, 7  # config/joystick/xbox360.yaml


def node_pid(name, timeout_s=60.0):
    """The process id of a node of this master (not another node of that name elsewhere),
    waiting for it to register; None if it does not."""
    deadline = time.time() + timeout_s
    while time.time() < deadline:
        try:
            uri = rosgraph.Master("/node_latency").lookupNode(name)
            return xmlrpc.client.ServerProxy(uri).getPid("/node_latency")[2]
        except (rosgraph.MasterError, OSError):
            time.sleep(0.2)
    return None


def cpu_ticks(pid):
    return sum(int(v) for v in open("/proc/%s/stat" % pid).read().split()[13:15])


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("rate_hz", type=float, nargs="?", default=100.0)
    parser.add_argument("seconds", type=float, nargs="?", default=20.0)
    parser.add_argument("--node", choices=sorted(NODE), default="rectifier")
    parser.add_argument("--status", action="store_true", help="subscribe to ~status too")
    args = parser.parse_args(rospy.myargv()[1:])
    rospy.init_node("node_latency", anonymous=True, disable_signals=True)

    start = time.time()
    lock = threading.Lock()
    waiting = []  # publish times of poses that no cmd_vel has followed yet
    latencies = []
    modes = []
    done = threading.Event()  # the measurement is over (the node will fail safe: no poses)

    def on_cmd(_):
        now = time.time()
        with lock:
            latencies.extend(now - t for t in waiting)
            waiting.clear()

    def on_status(msg):
        if done.is_set():
            return
        if not modes or not modes[-1].startswith(msg.mode_name):
            modes.append("%s at %.1f s%s" % (
                msg.mode_name, time.time() - start,
                "" if msg.mode_name == "ARMED" else " (%s, pose age %.3f s)" % (
                    msg.reason, msg.pose_age_s)))

    rospy.Subscriber("cmd_vel", Twist, on_cmd, tcp_nodelay=True)
    if args.status or args.node == "rectifier":
        # Needed to see the node arm; without --status it is dropped before the measurement.
        status_sub = rospy.Subscriber("rectifier_node/status", RectifierStatus, on_status)
    pose_pub = rospy.Publisher("pose", PoseStamped, queue_size=10, tcp_nodelay=True)
    joy_pub = rospy.Publisher("joy", Joy, queue_size=1, tcp_nodelay=True)
    pid = node_pid(NODE[args.node])
    if pid is None:
        print("node_latency: no node %s on this master" % NODE[args.node])
        return 1
    time.sleep(1.0)

    pose = PoseStamped()
    pose.header.frame_id = "world"
    pose.pose.position.x = 0.95  # 5 cm from the box's x_max wall (config/scenarios/box.yaml)
    pose.pose.position.z = 0.8
    pose.pose.orientation.w = 1.0
    joy = Joy()
    joy.axes = [0.0] * 8
    joy.buttons = [0] * 11

    def sticks(t):
        # Released, arm pressed, released (thrust stick down), then fly: hover-ish thrust, pitch
        # forward. The measurement starts at 3 s.
        joy.axes[THRUST_AXIS] = -1.0 if t < 1.5 else 0.7
        joy.axes[PITCH_AXIS] = 0.0 if t < 1.5 else 0.5
        joy.buttons[ARM_BUTTON] = 1 if 0.5 <= t < 1.0 else 0

    period = 1.0 / args.rate_hz
    warmup = 3.0 if args.node == "rectifier" else 1.0
    start = time.time()  # the first pose
    next_t = start
    modes.clear()
    k = 0
    measuring = False
    cpu_start = 0
    t_measure = start
    while not rospy.is_shutdown():
        now = time.time()
        t = now - start
        if not measuring and t >= warmup:
            measuring = True
            if not args.status and args.node == "rectifier":
                status_sub.unregister()
            with lock:
                waiting.clear()
                latencies.clear()
            cpu_start = cpu_ticks(pid)
            t_measure = now
        if measuring and now - t_measure >= args.seconds:
            break
        pose.header.stamp = rospy.Time.now()
        with lock:
            if measuring:
                waiting.append(time.time())
        pose_pub.publish(pose)
        if k % max(1, int(round(args.rate_hz / 50.0))) == 0:
            sticks(t)
            joy.header.stamp = rospy.Time.now()
            joy_pub.publish(joy)
        k += 1
        next_t += period
        time.sleep(max(0.0, next_t - time.time()))
    wall = time.time() - t_measure
    done.set()
    cpu = cpu_ticks(pid) - cpu_start
    clk_tck = float(subprocess.run(["getconf", "CLK_TCK"], stdout=subprocess.PIPE,
                                   text=True).stdout)
    time.sleep(0.3)
    with lock:
        lat = sorted(latencies)
    if not lat:
        print("node_latency: no cmd_vel received")
        return 1
    median = lat[len(lat) // 2] * 1e3
    p99 = lat[min(len(lat) - 1, int(0.99 * len(lat)))] * 1e3
    print("%s at %.0f Hz%s: %d poses, latency median %.3f ms, p99 %.3f ms, CPU %.1f %% of a "
          "core%s" % (args.node, args.rate_hz, " (+status)" if args.status else "", len(lat),
                      median, p99, 100.0 * cpu / clk_tck / wall,
                      (", modes " + " > ".join(modes)) if modes else ""))
    return 0


if __name__ == "__main__":
    sys.exit(main())
