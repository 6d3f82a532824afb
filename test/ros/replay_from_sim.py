#!/usr/bin/env python3
"""rostest: a bag recorded from the simulated closed loop replays to identical commands.

Starts `rosbag record` (joy, pose, cmd_vel, the rectifier's status and config, ground truth),
waits until it is registered, flies `roslaunch cbf_teleop sim.launch ... duration_s:=...` against
this test's master, stops the recorder, and runs `rectifier_replay` on the bag: it must exit
with 0 (every recorded tick and cmd_vel reproduced bit for bit) after comparing the whole armed
flight. The flight is flown into a training log (pilot_name, database), and the bag appended to
another with `rectifier_replay --training-db` gives the same round. Then the bag is cut at
random moments (seeded) with the rosbag API, each topic a few ms apart as rosbag record starts
and stops them, the latched ~config kept: each cut replays with exit 0, what it cannot check a
note; and a cut with one command changed in flight exits 2. No wall-clock assertions: only
generous timeouts, so a loaded machine passes too.
"""
import os
import random
import shutil
import signal
import sqlite3
import subprocess
import tempfile
import time
import unittest

import rosbag
import rosgraph
import roslib.packages
import rospy
import rostest
import yaml

TOPICS = ["/joy", "/pose", "/cmd_vel", "/rectifier_node/status", "/rectifier_node/config",
          "/ground_truth"]
RECORDER = "/replay_from_sim_recorder"


def find(package, executable):
    found = roslib.packages.find_node(package, executable)
    return found[0] if found else None


def stop(process):
    """SIGINT (roslaunch stops its nodes, the recorder closes its bag), then SIGKILL."""
    if process.poll() is not None:
        return
    process.send_signal(signal.SIGINT)
    try:
        process.wait(timeout=60)
    except subprocess.TimeoutExpired:
        process.kill()
        process.wait()


def cut(source, target, start, stop, rng, change_cmd_at=None):
    """Copies bag `source` to `target` with each topic's messages from `start` to `stop` (bag
    seconds, None: open), each topic's bounds moved by up to 40 ms (rosbag record starts and
    stops its subscriptions one by one); the latched config is kept whenever the recording
    started. With change_cmd_at, the first cmd_vel after that time gets 12345 PWM."""
    jitter = {t: (rng.uniform(-0.04, 0.04), rng.uniform(-0.04, 0.04)) for t in TOPICS}
    changed = False
    with rosbag.Bag(source) as bag_in, rosbag.Bag(target, "w") as bag_out:
        for topic, msg, t in bag_in.read_messages(raw=change_cmd_at is None):
            s = t.to_sec()
            lo = None if start is None else start + jitter[topic][0]
            hi = None if stop is None else stop + jitter[topic][1]
            if hi is not None and s > hi:
                continue
            if lo is not None and s < lo and topic != "/rectifier_node/config":
                continue
            if (change_cmd_at is not None and not changed and topic == "/cmd_vel"
                    and s > change_cmd_at):
                msg.linear.z = 12345.0
                changed = True
            bag_out.write(topic, msg, t, raw=change_cmd_at is None)


def registered(name):
    try:
        state = rosgraph.Master("/replay_from_sim").getSystemState()
    except Exception:  # the master may be busy on a loaded machine
        return False
    return any(name in nodes for _, nodes in state[1])  # [1]: subscriptions


class ReplayFromSim(unittest.TestCase):
    def setUp(self):
        self.work = tempfile.mkdtemp(prefix="replay_from_sim.")
        self.keep = False

    def tearDown(self):
        if self.keep:
            print("replay_from_sim: files kept in", self.work)
        else:
            shutil.rmtree(self.work, ignore_errors=True)

    def log(self, name):
        return open(os.path.join(self.work, name), "w")

    def test_recorded_flight_replays_bit_for_bit(self):
        rospy.init_node("replay_from_sim")
        scenario = rospy.get_param("~scenario", "box")
        pilot = rospy.get_param("~pilot", "wall_pusher")
        duration = float(rospy.get_param("~duration_s", 12.0))
        bag = os.path.join(self.work, "flight.bag")
        live_db = os.path.join(self.work, "live.sqlite")  # the training log of the flight
        replay = find("cbf_teleop", "rectifier_replay")
        self.assertIsNotNone(replay, "rectifier_replay is not built")
        record = find("rosbag", "record")
        command = [record] if record else ["rosbag", "record"]
        self.keep = True  # until it passed

        recorder = subprocess.Popen(command + ["-O", bag] + TOPICS + ["__name:=" + RECORDER[1:]],
                                    stdout=self.log("record.log"), stderr=subprocess.STDOUT)
        try:
            deadline = time.time() + 120.0
            while not registered(RECORDER) and time.time() < deadline:
                time.sleep(0.2)
            self.assertTrue(registered(RECORDER), "rosbag record did not subscribe")
            flight = subprocess.Popen(
                ["roslaunch", "cbf_teleop", "sim.launch", "scenario:=" + scenario,
                 "pilot:=" + pilot, "duration_s:=%g" % duration, "output:=log",
                 "pilot_name:=ada", "database:=" + live_db],
                stdout=self.log("launch.log"), stderr=subprocess.STDOUT)
            try:
                flight.wait(timeout=300)  # the simulator ends the launch after duration_s
            except subprocess.TimeoutExpired:
                stop(flight)
                self.fail("sim.launch did not end (launch.log)")
            self.assertEqual(flight.returncode, 0, "sim.launch failed (launch.log)")
        finally:
            stop(recorder)
        self.assertTrue(os.path.exists(bag), "no bag was written (record.log)")

        summary = os.path.join(self.work, "flight.yaml")
        result = subprocess.run([replay, bag, "--csv", os.path.join(self.work, "flight.csv"),
                                 "--summary", summary, "--no-progress"],
                                stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                                timeout=300)
        self.assertEqual(result.returncode, 0, "rectifier_replay:\n" + result.stdout)
        with open(summary) as f:
            s = yaml.safe_load(f)
        c = s["comparison"]
        self.assertEqual(c["result"], "matched", result.stdout)
        self.assertGreater(s["summary"]["armed_ticks"], 100, "the pilot hardly flew")
        self.assertGreater(s["summary"]["overridden_ticks"], 0, "the rectifier never acted")
        self.assertGreater(c["ticks_compared"], 50 * duration)
        self.assertEqual(c["cmd_vel_matched"], c["cmd_vel_checked"])

        # The recorded flight appended to another training log is the round the live node wrote:
        # the same pilot (the bag's training parameters), configuration and figures, up to the
        # last ticks the recorder may have missed at the end.
        replayed_db = os.path.join(self.work, "replayed.sqlite")
        result = subprocess.run([replay, bag, "--training-db", replayed_db, "--no-progress"],
                                stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                                timeout=300)
        self.assertEqual(result.returncode, 0, "rectifier_replay --training-db:\n" + result.stdout)
        self.assertIn("1 round(s) of ada appended", result.stdout)
        query = ("SELECT pilot, scenario, config_digest, ending, steps, rectified_steps, "
                 "overridden_steps, source FROM round_view")
        live = sqlite3.connect(live_db).execute(query).fetchall()
        replayed = sqlite3.connect(replayed_db).execute(query).fetchall()
        self.assertEqual(len(live), 1, live)
        self.assertEqual(len(replayed), 1, replayed)
        lp, ls, ld, le, lsteps, lrect, lover, lsrc = live[0]
        rp, rs, rd, re_, rsteps, rrect, rover, rsrc = replayed[0]
        self.assertEqual((rp, rs, rd), (lp, ls, ld))
        self.assertEqual((le, re_), ("stopped while armed", "stopped while armed"))
        self.assertEqual((lsrc, rsrc), ("live", "replay " + bag))
        self.assertLessEqual(rsteps, lsteps)
        self.assertGreater(rsteps, lsteps - 100)
        self.assertLessEqual(rover, lover)
        self.assertGreater(rover, 0)

        # Cut at random moments: never a mismatch.
        with rosbag.Bag(bag) as b:
            begin, end = b.get_start_time(), b.get_end_time()
        rng = random.Random(21)
        unchecked = 0
        for k in range(6):
            a, z = sorted(rng.uniform(begin + 0.5, end - 0.5) for _ in range(2))
            cut_from, cut_to = [(None, z), (a, None), (a, z)][k % 3]
            piece = os.path.join(self.work, "cut_%d.bag" % k)
            cut(bag, piece, cut_from, cut_to, rng)
            out = os.path.join(self.work, "cut_%d.yaml" % k)
            r = subprocess.run([replay, piece, "--summary", out, "--no-progress"],
                               stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                               timeout=300)
            what = "cut %d (%s to %s of %.1f to %.1f):\n%s" % (k, cut_from, cut_to, begin, end,
                                                               r.stdout)
            self.assertEqual(r.returncode, 0, what)
            with open(out) as f:
                cc = yaml.safe_load(f)["comparison"]
            self.assertNotEqual(cc["result"], "mismatched", what)
            if cut_from is None:
                self.assertEqual(cc["result"], "matched", what)
            unchecked += cc["cmd_vel_unchecked"] + cc["ticks_after_recording_end"]
        self.assertGreater(unchecked, 0, "no cut left anything unchecked: the cuts test nothing")

        # A command changed in flight, in a cut recording: still exit 2.
        piece = os.path.join(self.work, "cut_changed.bag")
        cut(bag, piece, None, end - 1.0, rng, change_cmd_at=begin + 0.5 * (end - begin))
        r = subprocess.run([replay, piece, "--no-progress"], stdout=subprocess.PIPE,
                           stderr=subprocess.STDOUT, text=True, timeout=300)
        self.assertEqual(r.returncode, 2, "a changed command in a cut bag:\n" + r.stdout)
        self.keep = False


if __name__ == "__main__":
    rostest.rosrun("cbf_teleop", "replay_from_sim", ReplayFromSim)
