#!/usr/bin/env python3
"""rostest: simulated time (/use_sim_time) that jumps backwards, as a replayed bag does when it
loops or is restarted (`rosbag play --clock -l`), that stops while the poses keep coming, or
that never starts (/use_sim_time left true with nothing on /clock).

  fault_sim_time.py [no_clock]

This test owns /clock (100 Hz, advancing with wall time) and stamps pose and joy with it. In
flight the clock jumps 30 s back and runs on from there. rectifier_node's step clock must keep
running (doc/conventions.md, "Time"): before, it froze at the time of the jump, so the gamepad looked 30 s
old and the joystick-lost hold lasted until the clock had caught up. Now the vehicle stays
ARMED, every pose and joy message on the new time base is used, cmd_vel never stops, /diagnostics
goes on, and no non-finite or out-of-range command is published. A clock that stops in flight
while the poses go on is a failsafe whose reason names the clock; with no clock at all the node
says so rather than "no pose"."""
import sys
import threading
import time
import unittest

import rospy
import rostest
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from rosgraph_msgs.msg import Clock

import fault_inputs as fi


class Diagnostics:
    """Every /diagnostics message, with its wall receive time."""

    def __init__(self):
        self.lock = threading.Lock()
        self.arrays = []
        rospy.Subscriber("/diagnostics", DiagnosticArray, self.on_array)

    def on_array(self, msg):
        with self.lock:
            self.arrays.append((time.time(), msg))

    def since(self, t):
        with self.lock:
            return [m for (w, m) in self.arrays if w >= t]

    def errors_since(self, t):
        return " | ".join(s.message for m in self.since(t) for s in m.status
                          if s.level == DiagnosticStatus.ERROR)


class SimClock:
    def __init__(self, start_s):
        self.pub = rospy.Publisher("/clock", Clock, queue_size=10)
        self.lock = threading.Lock()
        self.now = rospy.Time(start_s)
        self.running = True
        self.thread = threading.Thread(target=self.run, daemon=True)
        self.thread.start()

    def get(self):
        with self.lock:
            return self.now

    def jump(self, seconds):
        with self.lock:
            self.now += rospy.Duration(seconds)

    def stop(self):
        """No more /clock messages: ROS time stands still for every node."""
        with self.lock:
            self.running = False

    def resume(self):
        with self.lock:
            self.running = True

    def run(self):
        last = time.time()
        while not rospy.is_shutdown():
            time.sleep(0.01)
            wall = time.time()
            with self.lock:
                running = self.running
                if running:
                    self.now += rospy.Duration(wall - last)
                msg = Clock(clock=self.now)
            last = wall
            try:
                if running:
                    self.pub.publish(msg)
            except rospy.ROSException:  # shutting down
                break


class FaultSimTime(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("fault_sim_time")
        cls.clock = SimClock(1000.0)
        cls.watch = fi.Watch()
        cls.diagnostics = Diagnostics()
        cls.inputs = fi.Inputs(clock=cls.clock.get)

    def test_clock_jumping_back_30_s_in_flight(self):
        fi.settle(self, self.inputs, self.watch)
        fi.arm(self, self.inputs, self.watch)
        self.inputs.sticks(thrust=fi.HOVER_STICK)
        time.sleep(0.5)
        mark = self.watch.mark()
        stamp_before = self.watch.status.header.stamp
        cmds_before = self.watch.cmds
        t_jump = time.time()
        self.clock.jump(-30.0)
        time.sleep(3.0)  # longer than joy_timeout_s, joy_lost_hold_s and pose_timeout_s
        # /diagnostics runs on: diagnostic_updater's own period on ROS time would wait 30 s.
        self.assertGreaterEqual(len(self.diagnostics.since(t_jump)), 2)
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
        fi.disarm(self, self.inputs, self.watch)

    def test_clock_stopping_in_flight_while_poses_go_on(self):
        fi.settle(self, self.inputs, self.watch)
        fi.arm(self, self.inputs, self.watch)
        self.inputs.sticks(thrust=fi.HOVER_STICK)
        time.sleep(0.5)
        t_stop = time.time()
        cmds = self.watch.cmds
        self.clock.stop()  # poses and joy go on at 100 / 50 Hz, stamped with the frozen clock
        s = self.watch.wait_for(self, lambda s: s.mode_name != "ARMED", timeout=5.0,
                                what="the flight to end")
        self.assertEqual(s.mode_name, "FAILSAFE")
        self.assertIn("ROS time stands still", s.reason)
        self.assertTrue(s.clock_stalled)
        self.assertLess(time.time() - t_stop, 2.0, "ARMED on a frozen estimate for too long")
        # The descent is timed on the steady clock: it ends, and cmd_vel never stops.
        s = self.watch.wait_for(self, lambda s: s.mode_name == "DISARMED", timeout=10.0,
                                what="the descent to end")
        self.assertGreater(self.watch.cmds, cmds + 100)
        self.assertEqual(self.watch.bad_cmds, [])
        self.assertIn("/clock", self.diagnostics.errors_since(t_stop))
        fi.press(self.inputs, fi.ARM)
        s = self.watch.wait_for(self, lambda s: "arm refused" in s.reason, what="arm refused")
        self.assertIn("ROS time stands still", s.reason)
        self.clock.resume()
        self.watch.wait_for(self, lambda s: not s.clock_stalled, what="the clock running")
        fi.arm(self, self.inputs, self.watch)
        self.watch.check_serving(self)
        fi.disarm(self, self.inputs, self.watch)


class FaultNoClock(unittest.TestCase):
    """/use_sim_time true and nothing on /clock: ROS time is 0 for every node."""

    @classmethod
    def setUpClass(cls):
        rospy.init_node("fault_no_clock")
        cls.watch = fi.Watch()
        cls.diagnostics = Diagnostics()
        cls.inputs = fi.Inputs()  # stamps from rospy.Time.now(): 0

    def test_no_clock_says_so(self):
        s = self.watch.wait_for(self, lambda s: "ROS time" in s.reason, timeout=15.0,
                                what="a reason naming the clock")
        self.assertEqual(s.mode_name, "DISARMED")
        self.assertNotIn("no pose", s.reason)
        fi.press(self.inputs, fi.ARM)
        s = self.watch.wait_for(self, lambda s: "arm refused" in s.reason, what="arm refused")
        self.assertIn("ROS time stands still", s.reason)
        end = time.time() + 5.0
        while time.time() < end and "nothing publishes /clock" not in \
                self.diagnostics.errors_since(0.0):
            time.sleep(0.1)
        self.assertIn("nothing publishes /clock", self.diagnostics.errors_since(0.0))
        self.watch.check_serving(self)


if __name__ == "__main__":
    if "no_clock" in rospy.myargv(sys.argv)[1:]:
        rostest.rosrun("cbf_teleop", "fault_no_clock", FaultNoClock)
    else:
        rostest.rosrun("cbf_teleop", "fault_sim_time", FaultSimTime)
