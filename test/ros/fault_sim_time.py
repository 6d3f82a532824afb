#!/usr/bin/env python3
"""rostest: simulated time (/use_sim_time) that jumps backwards, as a replayed bag does when it
loops or is restarted (`rosbag play --clock -l`).

This test owns /clock (100 Hz, advancing with wall time) and stamps pose and joy with it. In
flight the clock jumps 30 s back and runs on from there. rectifier_node's step clock must keep
running (doc/conventions.md, "Time"): before, it froze at the time of the jump, so the gamepad looked 30 s
old and the joystick-lost hold lasted until the clock had caught up. Now the vehicle stays
ARMED, every pose and joy message on the new time base is used, cmd_vel never stops and no
non-finite or out-of-range command is published."""
import threading
import time
import unittest

import rospy
import rostest
from rosgraph_msgs.msg import Clock

import fault_inputs as fi


class SimClock:
    def __init__(self, start_s):
        self.pub = rospy.Publisher("/clock", Clock, queue_size=10)
        self.lock = threading.Lock()
        self.now = rospy.Time(start_s)
        self.thread = threading.Thread(target=self.run, daemon=True)
        self.thread.start()

    def get(self):
        with self.lock:
            return self.now

    def jump(self, seconds):
        with self.lock:
            self.now += rospy.Duration(seconds)

    def run(self):
        last = time.time()
        while not rospy.is_shutdown():
            time.sleep(0.01)
            wall = time.time()
            with self.lock:
                self.now += rospy.Duration(wall - last)
                msg = Clock(clock=self.now)
            last = wall
            self.pub.publish(msg)


class FaultSimTime(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("fault_sim_time")
        cls.clock = SimClock(1000.0)
        cls.watch = fi.Watch()
        cls.inputs = fi.Inputs(clock=cls.clock.get)

    def test_clock_jumping_back_30_s_in_flight(self):
        fi.settle(self, self.inputs, self.watch)
        fi.arm(self, self.inputs, self.watch)
        self.inputs.sticks(thrust=fi.HOVER_STICK)
        time.sleep(0.5)
        mark = self.watch.mark()
        stamp_before = self.watch.status.header.stamp
        cmds_before = self.watch.cmds
        self.clock.jump(-30.0)
        time.sleep(3.0)  # longer than joy_timeout_s, joy_lost_hold_s and pose_timeout_s
        self.assertEqual(set(self.watch.modes_since(mark)), {"ARMED"},
                         "modes after the jump: %s" % self.watch.modes[-6:])
        s = self.watch.status
        self.assertGreater(s.header.stamp, stamp_before)  # the step time ran on
        self.assertLess(abs(s.pose_age_s), 0.1)
        self.assertLess(s.joy_age_s, 0.2)
        self.assertGreater(self.watch.cmds, cmds_before + 100)  # ~300 at 100 Hz
        fi.disarm(self, self.inputs, self.watch)
        fi.arm(self, self.inputs, self.watch)
        self.watch.check_serving(self)


if __name__ == "__main__":
    rostest.rosrun("cbf_teleop", "fault_sim_time", FaultSimTime)
