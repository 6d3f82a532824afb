#!/usr/bin/env python3
"""rostest: ~markers_static is latched and holds every constraint; ~markers (moving parts)
arrives at about marker_rate_hz (20 Hz in config/rectifier.yaml), not at the control rate."""
import time
import unittest

import rospy
import rostest
from visualization_msgs.msg import MarkerArray


class Markers(unittest.TestCase):
    def test_static_latched_and_moving_at_rate(self):
        rospy.init_node("markers_check")
        time.sleep(2.0)  # subscribe well after the node has published: only a latch delivers
        static = []
        rospy.Subscriber("rectifier_node/markers_static", MarkerArray, static.append)
        end = time.time() + 20.0
        while not static and time.time() < end:
            time.sleep(0.05)
        self.assertTrue(static, "no latched constraint markers")
        namespaces = {m.ns for m in static[0].markers}
        self.assertIn("constraints/obstacle", namespaces)
        self.assertIn("constraints/box", namespaces)
        self.assertTrue(all(m.header.frame_id == "world" for m in static[0].markers))

        stamps = []
        rospy.Subscriber("rectifier_node/markers", MarkerArray,
                         lambda msg: stamps.append(time.time()))
        end = time.time() + 20.0
        while len(stamps) < 61 and time.time() < end:
            time.sleep(0.05)
        self.assertGreater(len(stamps), 20, "moving markers too rare")
        rate = (len(stamps) - 1) / (stamps[-1] - stamps[0])
        # 20 Hz stated; a loaded machine may deliver late, never ten times too often.
        self.assertGreater(rate, 8.0)
        self.assertLess(rate, 35.0)


if __name__ == "__main__":
    rostest.rosrun("cbf_teleop", "markers", Markers)
