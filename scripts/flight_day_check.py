#!/usr/bin/env python3
"""Started by teleop.launch: one clear line for each flight-day piece that is missing.

At once: each driver package that is not installed (roslaunch itself only prints a red
"cannot launch node of type" among the start-up noise and goes on). After --wait seconds, once:
each expected connection that is not there (cmd_vel without a subscriber, no `emergency`
service, nobody publishing the pose or joy). The rectifier itself refuses to arm without the
link and reports the same in ~status and /diagnostics; this node only makes it obvious at launch.

  flight_day_check.py --crazyflie-driver true --joy-package true --cmd-vel /crazyflie/cmd_vel \
      --emergency /crazyflie/emergency --pose /vrpn_client_node/crazyflie/pose --joy /crazyflie/joy
"""
import argparse
import sys
import time

import rosgraph
import rospkg
import rospy

HINTS = {
    "crazyflie_driver": "crazyflie_server will not start and the rectifier will refuse to arm "
                        "(no cmd_vel subscriber); install it with scripts/get_drivers.sh "
                        "(doc/flight_day.md)",
    "joy": "joy_node will not start; install it with scripts/get_drivers.sh, or use "
           "use_joy_package:=false for cbf_teleop's joystick_node",
}


def missing_packages(names):
    pack = rospkg.RosPack()
    missing = []
    for name in names:
        try:
            pack.get_path(name)
        except rospkg.ResourceNotFound:
            missing.append(name)
    return missing


def missing_connections(state, cmd_vel, emergency, pose, joy):
    publishers, subscribers, services = (dict(entries) for entries in state)
    lines = []
    if cmd_vel and not subscribers.get(cmd_vel):
        lines.append("%s has no subscriber: no crazyflie_server, or crazyflie_add has not added the "
                     "vehicle (switch it on, then run crazyflie_add again); arming is refused"
                     % cmd_vel)
    if emergency and emergency not in services:
        lines.append("no service %s: the emergency stop can only send zero thrust" % emergency)
    if pose and not publishers.get(pose):
        lines.append("nobody publishes %s: start your mocap driver or set pose_topic:=" % pose)
    if joy and not publishers.get(joy):
        lines.append("nobody publishes %s: no gamepad driver" % joy)
    return lines


def main(argv):
    parser = argparse.ArgumentParser()
    parser.add_argument("--crazyflie-driver", default="true", help="check crazyflie_driver")
    parser.add_argument("--joy-package", default="true", help="check joy")
    parser.add_argument("--cmd-vel", default="")
    parser.add_argument("--emergency", default="")
    parser.add_argument("--pose", default="")
    parser.add_argument("--joy", default="")
    parser.add_argument("--wait", type=float, default=10.0, help="seconds before the check")
    args = parser.parse_args(rospy.myargv(argv)[1:])
    rospy.init_node("flight_day_check")
    wanted = [name for name, flag in (("crazyflie_driver", args.crazyflie_driver),
                                      ("joy", args.joy_package)) if flag.lower() == "true"]
    for name in missing_packages(wanted):
        rospy.logerr("flight day: %s is not installed: %s", name, HINTS.get(name, ""))
    end = time.time() + args.wait
    while time.time() < end and not rospy.is_shutdown():
        time.sleep(0.1)
    if rospy.is_shutdown():
        return 0
    state = rosgraph.Master(rospy.get_name()).getSystemState()
    lines = missing_connections(state, args.cmd_vel, args.emergency, args.pose, args.joy)
    for line in lines:
        rospy.logerr("flight day: %s", line)
    if not lines:
        rospy.loginfo("flight day: driver, emergency service, pose and gamepad are all there")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
