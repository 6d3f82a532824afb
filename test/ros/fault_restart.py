#!/usr/bin/env python3
"""rostest: rectifier_node killed mid-flight and started again by roslaunch (respawn).

The pilot does not notice and keeps the thrust stick at hover with Start held. The new process
must come up DISARMED with zero thrust, take the held Start as its baseline (never an arm
request), refuse arming while the thrust stick is up, and arm normally once the pilot lowers
the stick and presses Start. No non-finite or out-of-range command at any time."""
import time
import unittest

import rosnode
import rospy
import rostest

import fault_inputs as fi


class FaultRestart(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("fault_restart")
        cls.watch = fi.Watch()
        cls.inputs = fi.Inputs()

    def test_restart_mid_flight_comes_back_disarmed(self):
        fi.settle(self, self.inputs, self.watch)
        fi.arm(self, self.inputs, self.watch)
        self.inputs.sticks(thrust=fi.HOVER_STICK)
        time.sleep(0.3)
        first = self.watch.status.header.stamp
        ticks = self.watch.status.tick
        self.inputs.sticks(thrust=fi.HOVER_STICK, buttons=(fi.ARM,))
        rosnode.kill_nodes(["/rectifier_node"])
        # A new process: its tick counter starts again from 0.
        s = self.watch.wait_for(self, lambda s: s.header.stamp > first and s.tick < ticks,
                                timeout=60.0, what="the respawned rectifier_node")
        self.assertEqual(s.mode_name, "DISARMED")
        time.sleep(1.0)  # Start held and the thrust stick up the whole time: still DISARMED
        self.assertEqual(self.watch.status.mode_name, "DISARMED")
        self.assertEqual(self.watch.last_cmd.linear.z, 0.0)
        fi.press(self.inputs, fi.ARM, thrust=fi.HOVER_STICK)
        s = self.watch.wait_for(self, lambda s: "arm refused" in s.reason, what="arm refused")
        self.assertIn("thrust stick not low", s.reason)
        fi.arm(self, self.inputs, self.watch)
        self.watch.check_serving(self)


if __name__ == "__main__":
    rostest.rosrun("cbf_teleop", "fault_restart", FaultRestart)
