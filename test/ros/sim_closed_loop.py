#!/usr/bin/env python3
"""rostest: the simulated closed loop through ROS (quadrotor_sim_node + rectifier_node +
pilot_node), in lock-step simulated time. Watches ground truth for `duration_s` simulated seconds
from arming and checks what ROS adds to the core's closed loop: the three nodes find each other's
topics, the pilot arms through the gamepad topic and flies (2/3 of the time above 0.3 m), cmd_vel's
conventions fly the vehicle where the rectifier meant (nothing crashes, the true position never
leaves the scenario's safe set by more than `max_violation_m` once inside it; h below is written
out independently of the core), and the rectifier stops every adversary and leaves the expert
alone.

The exact claims (the expert overridden on no step at all, over many seeds) are the core's
lock-step closed loop's, test_closed_loop_sim, which flies the same configuration bit for bit.
Through ROS the loop is lock-step but not bit for bit: the nodes talk over TCP, the rectifier's
heartbeat timer fires from /clock on its own thread, and which pose and which gamepad sample a
step sees can differ by one frame between runs; on a loaded machine the simulator's wait for the
rectifier can time out and advance without it. So the expert gets a tolerance here,
`max_expert_override_fraction` of its ARMED steps (see the .test file for why that value)."""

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
        pilot = rospy.get_param("~pilot")
        duration = rospy.get_param("~duration_s")
        min_airborne = 2.0 / 3.0 * duration  # the scripts take off, fly, land
        bound = rospy.get_param("~max_violation_m")
        expert_tolerance = rospy.get_param("~max_expert_override_fraction")
        wall_timeout = rospy.get_param("~wall_timeout_s")
        arm_within_s = 20.0  # simulated seconds from the rectifier's first status
        h = H[scenario]
        state = {"inside": False, "worst": 0.0, "worst_at": None, "crashed": "", "armed": False,
                 "overridden": 0, "steps": 0, "airborne": 0.0, "last_stamp": None, "t": 0.0,
                 "armed_at": None, "heard_at": None, "last_mode": "no status heard"}

        def on_truth(msg):
            p = (msg.pose.pose.position.x, msg.pose.pose.position.y, msg.pose.pose.position.z)
            t = msg.header.stamp.to_sec()
            if state["last_stamp"] is not None and p[2] > 0.3:
                state["airborne"] += t - state["last_stamp"]
            state["last_stamp"] = t
            state["t"] = t
            value = h(p)
            if value >= 0.0:
                state["inside"] = True
            if state["inside"] and value < state["worst"]:
                state["worst"] = value
                state["worst_at"] = (t, p)

        def on_sim(msg):
            if msg.crashed and not state["crashed"]:
                state["crashed"] = "%s at %.2f s, %.2f m/s" % (
                    msg.crash_reason, msg.crash_time_s, msg.crash_speed_mps)

        def on_status(msg):
            if state["heard_at"] is None:
                state["heard_at"] = msg.header.stamp.to_sec()
            state["last_mode"] = "%s (%s)" % (msg.mode_name, msg.reason)
            if msg.mode_name == "ARMED":
                ages.append(msg.pose_age_s)
                state["armed"] = True
                if state["armed_at"] is None:
                    state["armed_at"] = msg.header.stamp.to_sec()
                state["steps"] += 1
                state["overridden"] += 1 if msg.overridden else 0

        ages = []
        # queue_size=None: unbounded, so a slow checker lags but never misses a sample.
        rospy.Subscriber("ground_truth", Odometry, on_truth, queue_size=None)
        rospy.Subscriber("quadrotor_sim_node/status", SimStatus, on_sim, queue_size=None)
        rospy.Subscriber("rectifier_node/status", RectifierStatus, on_status, queue_size=None)
        end = time.time() + wall_timeout

        def flown():
            return 0.0 if state["armed_at"] is None else state["t"] - state["armed_at"]

        def arming_overdue():
            # The pilot arms 1 s after the rectifier is ready (DISARMED, pose and gamepad
            # heard), and the rectifier is ready a few poses after it first speaks.
            return (state["armed_at"] is None and state["heard_at"] is not None
                    and state["t"] - state["heard_at"] > arm_within_s)

        while (time.time() < end and flown() < duration and not arming_overdue()
               and not rospy.is_shutdown()):
            time.sleep(0.05)
        what = "%s/%s: %.1f s simulated from arming (%.1f s airborne; rectifier last said %s)" % (
            scenario, pilot, flown(), state["airborne"], state["last_mode"])
        if ages:
            ages.sort()
            rospy.loginfo("pose age at the rectifier [ms]: min %.1f p1 %.1f median %.1f max %.1f; "
                          "%d of %d steps saw a pose from the future", 1e3 * ages[0],
                          1e3 * ages[len(ages) // 100], 1e3 * ages[len(ages) // 2], 1e3 * ages[-1],
                          sum(1 for a in ages if a < 0.0), len(ages))
        rospy.loginfo("%s: deepest %.4f m, overridden %d of %d steps", what,
                      max(0.0, -state["worst"]), state["overridden"], state["steps"])
        self.assertTrue(state["armed"], what + ": the pilot never armed" + (
            " (no rectifier status)" if state["heard_at"] is None else
            " within %.0f simulated s of the rectifier's first status" % arm_within_s))
        self.assertGreaterEqual(flown(), duration,
                                what + ": not done within %.0f s of wall time" % wall_timeout)
        self.assertGreaterEqual(state["airborne"], min_airborne, what + ": barely flew")
        self.assertEqual(state["crashed"], "", what + ": crashed: " + state["crashed"])
        self.assertGreaterEqual(
            state["worst"], -bound, "%s: %.4f m outside the safe set at %s" % (
                what, -state["worst"], state["worst_at"]))
        if pilot == "expert":
            share = state["overridden"] / max(1, state["steps"])
            self.assertLessEqual(share, expert_tolerance, "%s: the expert was overridden in %d "
                                 "of %d steps (%.2f %%, tolerance %.2f %%)" % (
                                     what, state["overridden"], state["steps"], 100 * share,
                                     100 * expert_tolerance))
        elif pilot != "novice":
            self.assertGreater(state["overridden"], 0, what + ": the adversary was never stopped")


if __name__ == "__main__":
    rostest.rosrun("cbf_teleop", "sim_closed_loop", SimClosedLoop)
