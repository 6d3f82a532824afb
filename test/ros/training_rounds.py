#!/usr/bin/env python3
"""rostest: a practice round through ROS. A novice flies the box in lock-step simulation with
pilot_name:=ada, a training log and rumble:=true. Checks: ~status names the pilot, counts the
round and says the log is ok; the feedback on joy/set_feedback (this node stands in for joy) is
rumble for both motors in [0, 1], non-zero while overridden, at most max_rate_hz in simulated
time, and zero once disarmed; while this process holds the log open read-only inside a read
transaction the node keeps writing; and the finished round is in the file, disarmed, with its
figures."""
import os
import sqlite3
import time
import unittest

import rospy
import rostest
from cbf_teleop.msg import RectifierStatus
from sensor_msgs.msg import JoyFeedback, JoyFeedbackArray

MAX_RATE_HZ = 10.0  # config/training.yaml: training.rumble.max_rate_hz


class TrainingRounds(unittest.TestCase):
    def test_round(self):
        rospy.init_node("training_rounds_check")
        db = rospy.get_param("~database")
        wall_timeout = rospy.get_param("~wall_timeout_s")
        s = {"status": None, "armed": False, "disarmed_after": False, "feedback": [],
             "round_seen": 0, "log_states": set(), "pilot": ""}

        def on_status(msg):
            s["status"] = msg
            s["log_states"].add(msg.training_log)
            s["pilot"] = msg.pilot_name
            if msg.mode == RectifierStatus.MODE_ARMED:
                s["armed"] = True
                s["round_seen"] = max(s["round_seen"], msg.round)
            elif s["armed"] and msg.mode == RectifierStatus.MODE_DISARMED:
                s["disarmed_after"] = True

        def on_feedback(msg):
            s["feedback"].append((rospy.get_time(), msg, s["status"].mode if s["status"] else None))

        rospy.Subscriber("/rectifier_node/status", RectifierStatus, on_status, queue_size=100)
        rospy.Subscriber("/joy/set_feedback", JoyFeedbackArray, on_feedback, queue_size=100)
        start = time.time()

        def wait(cond, what):
            while not cond():
                if time.time() - start > wall_timeout:
                    self.fail("timed out waiting for " + what)
                time.sleep(0.05)

        wait(lambda: s["armed"], "the pilot to arm")
        # A second process' view: read-only, a read transaction held across the node's writes.
        wait(lambda: os.path.exists(db), "the training log's file")
        reader = sqlite3.connect("file:%s?mode=ro" % db, uri=True, timeout=5.0)
        reader.execute("BEGIN")
        reader.execute("SELECT count(*) FROM rounds").fetchone()
        t_hold = rospy.get_time()
        wait(lambda: rospy.get_time() > t_hold + 5.0, "5 s of flight with the reader open")
        reader.execute("COMMIT")
        in_file = reader.execute("SELECT max(steps) FROM rounds").fetchone()[0]
        reader.close()
        self.assertGreater(in_file or 0, 100, "the node did not write the running round")

        wait(lambda: s["disarmed_after"], "the pilot to land and disarm")
        wait(lambda: bool(s["feedback"]) and s["feedback"][-1][1].array[0].intensity == 0.0,
             "the rumble to stop")
        self.assertEqual(s["pilot"], "ada")
        self.assertEqual(s["round_seen"], 1)
        self.assertTrue(s["log_states"] <= {"starting", "ok"}, s["log_states"])

        fb = s["feedback"]
        nonzero = [f for f in fb if f[1].array[0].intensity > 0.0]
        self.assertGreater(len(nonzero), 0, "the novice was overridden but the pad never rumbled")
        for t, msg, mode in fb:
            self.assertEqual([f.type for f in msg.array], [JoyFeedback.TYPE_RUMBLE] * 2)
            self.assertEqual([f.id for f in msg.array], [0, 1])
            self.assertTrue(all(0.0 <= f.intensity <= 1.0 for f in msg.array))
        # Rises at most MAX_RATE_HZ (a stop may follow a rise at once).
        rises = [t for t, msg, _ in fb if msg.array[0].intensity > 0.0]
        flown = fb[-1][0] - fb[0][0]
        self.assertLessEqual(len(rises), MAX_RATE_HZ * flown + 2)

        # The round in the file: the node writes the end off its loop; give it a moment.
        deadline = time.time() + 10.0
        while True:
            con = sqlite3.connect("file:%s?mode=ro" % db, uri=True, timeout=5.0)
            rows = con.execute(
                "SELECT pilot, scenario, vehicle, source, ending, steps, rectified_steps, "
                "overridden_steps, expertise_acceleration_m2ps4, airborne_s FROM round_view"
            ).fetchall()
            constraints = con.execute("SELECT count(*) FROM round_constraints").fetchone()[0]
            con.close()
            if rows and rows[0][4] != "in progress" or time.time() > deadline:
                break
            time.sleep(0.2)
        self.assertEqual(len(rows), 1, rows)
        pilot, scenario, vehicle, source, ending, steps, rectified, overridden, expertise, air = rows[0]
        self.assertEqual((pilot, scenario, vehicle, source, ending), ("ada", "box", "sim", "live", "disarmed"))
        self.assertGreater(rectified, 1000)
        self.assertGreater(overridden, 0)
        self.assertGreater(expertise, 0.0)
        self.assertGreater(air, 15.0)
        self.assertGreater(constraints, 0)


if __name__ == "__main__":
    rostest.rosrun("cbf_teleop", "training_rounds", TrainingRounds)
