#!/usr/bin/env python3
"""rostest: the simulated closed loop through ROS (quadrotor_sim_node + rectifier_node +
pilot_node). Watches ground truth for `duration_s` of flight and checks: the vehicle armed and
flew, the rectifier overrode the adversarial pilot, nothing crashed, and the true position
stayed within `max_violation_m` of the scenario's safe set once inside it. The long, exact
coverage runs in lock-step in the core (test_closed_loop_sim); this one proves the wiring and
stays tolerant of a loaded machine (a margin well above the lock-step figure)."""
import math
import time
import unittest

import rospy
import rostest
from cbf_teleop.msg import RectifierStatus, SimStatus
from nav_msgs.msg import Odometry


def box_h(p, lo=(-1.0, -1.0, 0.6), hi=(1.0, 1.0, 1.0)):
    return min(min(p[i] - lo[i], hi[i] - p[i]) for i in range(3))


def tube_h(p):
    rho = math.hypot(p[0], p[1])
    return min(rho - 0.6, 0.8 - rho, p[2] - 0.6, 1.0 - p[2])


def obstacle_h(p):
    a, b, c, d = 0.1 + 0.25, 0.2 + 0.25, 0.4 + 0.25, 0.25
    f = (abs(p[0]) / a) ** 4 + (abs(p[1]) / b) ** 4 + (abs(p[2] - 0.4) / c) ** 4
    return min(min(a, b, c) * (f ** 0.25 - 1.0), box_h(p))


H = {"box": box_h, "tube": tube_h, "obstacle": obstacle_h}


class SimClosedLoop(unittest.TestCase):
    def test_flight(self):
        rospy.init_node("sim_closed_loop_check")
        scenario = rospy.get_param("~scenario")
        duration = rospy.get_param("~duration_s")
        bound = rospy.get_param("~max_violation_m")
        h = H[scenario]
        state = {"inside": False, "worst": 0.0, "crashed": False, "armed": False,
                 "overridden": 0, "airborne": 0.0, "t": None}

        def on_truth(msg):
            p = (msg.pose.pose.position.x, msg.pose.pose.position.y, msg.pose.pose.position.z)
            value = h(p)
            if value >= 0.0:
                state["inside"] = True
            if state["inside"]:
                state["worst"] = min(state["worst"], value)
            if p[2] > 0.3:
                state["airborne"] += 0.01

        def on_sim(msg):
            state["crashed"] |= msg.crashed

        def on_status(msg):
            state["armed"] |= msg.mode_name == "ARMED"
            state["overridden"] += 1 if msg.overridden else 0

        rospy.Subscriber("ground_truth", Odometry, on_truth)
        rospy.Subscriber("quadrotor_sim_node/status", SimStatus, on_sim)
        rospy.Subscriber("rectifier_node/status", RectifierStatus, on_status)
        end = time.time() + duration + 30.0  # start-up on a loaded machine
        while time.time() < end and state["airborne"] < duration and not rospy.is_shutdown():
            time.sleep(0.1)
        self.assertTrue(state["armed"], "the pilot never armed")
        self.assertGreater(state["airborne"], 0.3 * duration, "the vehicle barely flew")
        self.assertFalse(state["crashed"])
        self.assertGreater(state["overridden"], 0, "the adversarial pilot was never stopped")
        self.assertGreaterEqual(state["worst"], -bound,
                                "%s: %.3f m outside the safe set" % (scenario, -state["worst"]))


if __name__ == "__main__":
    rostest.rosrun("cbf_teleop", "sim_closed_loop", SimClosedLoop)
