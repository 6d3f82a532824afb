#!/usr/bin/env python3
"""rostest: a soak of rectifier_node under sim.launch (lock-step simulated time, so that a loaded
machine changes the wall time and nothing else): sorties flown one after another for
`duration_s` of wall time by a gamepad this test holds — arm, climb to 0.8 m, push the sticks
into the box's walls, put the gamepad down for the node to land and disarm (the joystick-lost
failsafe: hold, descent, landed), every third time in the middle of a push — while the node's
resident memory and CPU time are sampled from /proc.

Checks: the node lives throughout (one process, never respawned) and never stops publishing,
every sortie arms, lands through the joystick-lost failsafe and ends DISARMED, no command is
ever non-finite or out of range, and the node's memory is flat after the first sortie (growth at
most max_rss_growth_kb). CPU use and the simulator's verdict on each touchdown are reported, not
judged; the vehicle is carried back to its start after each sortie (quadrotor_sim_node's
~reset). Timing-tolerant: generous timeouts only.
The default run is short; scripts/test.sh's long mode flies an hour (duration_s:=3600).
"""
import os
import threading
import time
import unittest
import xmlrpc.client

import rosgraph
import rospy
import rostest
from cbf_teleop.msg import SimStatus
from nav_msgs.msg import Odometry
from sensor_msgs.msg import Joy
from std_srvs.srv import Trigger

import fault_inputs
from fault_inputs import ARM, DISARM, NUM_AXES, NUM_BUTTONS, PITCH_AXIS, ROLL_AXIS, THRUST_AXIS

NODE = "/rectifier_node"
CLOCK_TICKS = os.sysconf("SC_CLK_TCK")


def node_pid(name):
    """The process id of ROS node `name`, from its own XML-RPC server."""
    master = rosgraph.Master("/soak_sim")
    uri = master.lookupNode(name)
    code, _, pid = xmlrpc.client.ServerProxy(uri).getPid("/soak_sim")
    if code != 1:
        raise RuntimeError("getPid of %s failed" % name)
    return int(pid)


def sample(pid):
    """(resident set size [kB], user + system CPU time [s]) of process `pid`, or None."""
    try:
        with open("/proc/%d/status" % pid) as f:
            rss = next(int(line.split()[1]) for line in f if line.startswith("VmRSS:"))
        with open("/proc/%d/stat" % pid) as f:
            fields = f.read().rsplit(")", 1)[1].split()
        cpu = (int(fields[11]) + int(fields[12])) / CLOCK_TICKS  # utime, stime
        return rss, cpu
    except (OSError, StopIteration, ValueError, IndexError):
        return None


class Gamepad:
    """Publishes `joy` every 10 ms of wall time from a background thread (xbox360 layout),
    stamped with ROS time (lock-step: the simulator waits for a recent one); `alive` False
    stops it (a dead gamepad)."""

    def __init__(self):
        self.pub = rospy.Publisher("joy", Joy, queue_size=10)
        self.lock = threading.Lock()
        self.axes = [0.0] * NUM_AXES
        self.buttons = [0] * NUM_BUTTONS
        self.alive = True
        threading.Thread(target=self.run, daemon=True).start()

    def sticks(self, roll=0.0, pitch=0.0, thrust=0.0, buttons=()):
        axes = [0.0] * NUM_AXES
        axes[ROLL_AXIS] = -roll
        axes[PITCH_AXIS] = pitch
        axes[THRUST_AXIS] = max(-1.0, min(1.0, thrust))
        b = [0] * NUM_BUTTONS
        for i in buttons:
            b[i] = 1
        with self.lock:
            self.axes, self.buttons = axes, b

    def run(self):
        while not rospy.is_shutdown():
            time.sleep(0.01)
            with self.lock:
                if not self.alive:
                    continue
                msg = Joy()
                msg.header.stamp = rospy.Time.now()
                msg.axes, msg.buttons = list(self.axes), list(self.buttons)
            self.pub.publish(msg)


class SoakSim(unittest.TestCase):
    def setUp(self):
        rospy.init_node("soak_sim")
        self.duration = float(rospy.get_param("~duration_s"))
        self.sortie_s = float(rospy.get_param("~sortie_s", 30.0))
        self.sample_period = float(rospy.get_param("~sample_period_s", 5.0))
        self.max_growth_kb = float(rospy.get_param("~max_rss_growth_kb", 2048.0))
        self.watch = fault_inputs.Watch()
        self.pad = Gamepad()
        self.truth = None
        rospy.Subscriber("ground_truth", Odometry, self.on_truth, queue_size=1)
        self.crashes = []  # what each crash was
        self.crashed = False
        rospy.Subscriber("quadrotor_sim_node/status", SimStatus, self.on_sim, queue_size=10)
        self.samples = []  # (wall time, rss kB, cpu s)
        self.sortie_started = []  # sample index at the start of each sortie

    def on_truth(self, msg):
        self.truth = msg

    def on_sim(self, msg):
        if msg.crashed and not self.crashed:
            self.crashes.append("%s at %.1f s, %.2f m/s" % (
                msg.crash_reason, msg.crash_time_s, msg.crash_speed_mps))
        self.crashed = msg.crashed

    def carry_back(self):
        """The vehicle back on the floor at its start (quadrotor_sim_node's ~reset), as someone
        carries it back between flights; a crash is cleared with it."""
        rospy.wait_for_service("quadrotor_sim_node/reset", timeout=30.0)
        rospy.ServiceProxy("quadrotor_sim_node/reset", Trigger)()

    def wait(self, what, predicate, timeout):
        end = time.time() + timeout
        while time.time() < end and not rospy.is_shutdown():
            s = self.watch.status
            if s is not None and predicate(s):
                return True
            time.sleep(0.02)
        s = self.watch.status
        self.fail("timed out after %.0f s waiting for %s; last status: %s (%s)" % (
            timeout, what, s.mode_name if s else None, s.reason if s else None))

    def take_sample(self, pid):
        s = sample(pid)
        self.assertIsNotNone(s, "rectifier_node (pid %d) is gone" % pid)
        self.samples.append((time.time(), s[0], s[1]))

    def elapsed(self, since):
        """Simulated seconds since `since` (rospy.get_time(): /clock in lock-step)."""
        return rospy.get_time() - since

    def pause(self, seconds):
        """Waits `seconds` of simulated time (at most a minute of wall time)."""
        start, wall = rospy.get_time(), time.time()
        while (self.elapsed(start) < seconds and time.time() - wall < 60.0
               and not rospy.is_shutdown()):
            time.sleep(0.01)

    def hold(self, seconds, z_ref, pid, roll=0.0, pitch=0.0):
        """Flies for `seconds` of simulated time: height PD on ground truth to z_ref (a callable
        of elapsed s) with the given sticks, sampling the node now and then."""
        start, wall = rospy.get_time(), time.time()
        while (self.elapsed(start) < seconds and time.time() - wall < 120.0
               and not rospy.is_shutdown()):
            t = self.elapsed(start)
            z, vz = 0.0, 0.0
            if self.truth is not None:
                z = self.truth.pose.pose.position.z
                vz = self.truth.twist.twist.linear.z
            thrust = fault_inputs.HOVER_STICK + 0.25 * (z_ref(t) - z) - 0.15 * vz
            self.pad.sticks(roll=roll, pitch=pitch, thrust=thrust)
            if not self.samples or time.time() - self.samples[-1][0] >= self.sample_period:
                self.take_sample(pid)
            time.sleep(0.01)

    def press(self, button):
        self.pad.sticks(thrust=-1.0)
        self.pause(0.3)
        self.pad.sticks(thrust=-1.0, buttons=(button,))
        self.pause(0.3)
        self.pad.sticks(thrust=-1.0)
        self.pause(0.2)

    def modes_since(self, mark):
        """(mode name, reason) each time they changed since watch.mark() returned `mark`."""
        with self.watch.lock:
            return list(self.watch.modes[max(0, mark - 1):])

    def sortie(self, index, pid):
        """One sortie; returns the (mode, reason) pairs it went through.

        The box's floor barrier (0.6 m) holds an ARMED vehicle above the ground, and disarming
        there drops it: the pilot lands by putting the gamepad down, and the node's
        joystick-lost failsafe (hold, descent, landed) sets it down and disarms. Every third
        sortie the gamepad dies in the middle of a push instead."""
        self.pad.sticks(thrust=-1.0)
        self.pad.alive = True
        self.wait("DISARMED and ready to arm",
                  lambda s: s.mode_name == "DISARMED" and s.not_ready == "", timeout=60.0)
        mark = self.watch.mark()
        self.press(DISARM)  # on the ground: nothing happens
        self.press(ARM)
        self.wait("ARMED", lambda s: s.mode_name == "ARMED", timeout=30.0)
        self.hold(4.0, lambda t: min(0.8, 0.2 + 0.2 * t), pid)  # climb
        pushes = [(1.0, 0.0), (0.0, 1.0), (-1.0, 0.0), (0.0, -1.0), (0.7, 0.7), (-0.7, -0.7)]
        flying = max(6.0, self.sortie_s - 12.0)
        dead_in_flight = index % 3 == 2
        start = rospy.get_time()
        k = 0
        while self.elapsed(start) < flying and not rospy.is_shutdown():
            roll, pitch = pushes[k % len(pushes)]
            self.hold(1.5, lambda t: 0.8, pid, roll=roll, pitch=pitch)  # into a wall
            if dead_in_flight and self.elapsed(start) > flying / 2:
                break
            self.hold(1.5, lambda t: 0.8, pid, roll=-0.5 * roll, pitch=-0.5 * pitch)  # back
            k += 1
        if not dead_in_flight:
            self.hold(3.0, lambda t: 0.8, pid)  # back to a hover
        self.pad.alive = False
        self.wait("DISARMED after the joystick-lost failsafe's landing",
                  lambda s: s.mode_name == "DISARMED", timeout=90.0)
        self.pause(1.0)
        self.carry_back()
        return self.modes_since(mark)

    def test_soak(self):
        self.wait("the rectifier's status", lambda s: True, timeout=120.0)
        pid = node_pid(NODE)
        self.take_sample(pid)
        begin = time.time()
        sorties = []
        while time.time() - begin < self.duration and not rospy.is_shutdown():
            self.sortie_started.append(len(self.samples))
            modes = self.sortie(len(sorties), pid)
            sorties.append(modes)
            self.watch.check_serving(self)
        self.take_sample(pid)
        self.assertEqual(node_pid(NODE), pid, "rectifier_node was restarted")

        wall = self.samples[-1][0] - self.samples[0][0]
        cpu = self.samples[-1][2] - self.samples[0][2]
        warm = self.samples[self.sortie_started[1]] if len(self.sortie_started) > 1 else \
            self.samples[0]
        rss_after = [s[1] for s in self.samples if s[0] >= warm[0]]
        growth = max(rss_after) - warm[1]
        def failsafes(modes, cause):
            return sum(1 for m, reason in modes if m == "FAILSAFE" and cause in reason)
        joystick = sum(failsafes(m, "joystick") for m in sorties)
        others = sum(1 for modes in sorties for m, r in modes
                     if m == "FAILSAFE" and "joystick" not in r)
        rospy.loginfo("soak_sim: %d sorties (%d joystick-lost failsafes, %d other failsafes) in "
                      "%.0f s; rectifier_node RSS %d kB at the start, %d kB after the first "
                      "sortie, %d kB at most after it, %d kB at the end; CPU %.1f %% of one core",
                      len(sorties), joystick, others, wall, self.samples[0][1], warm[1],
                      max(rss_after), self.samples[-1][1], 100.0 * cpu / max(wall, 1e-9))
        if self.crashes:
            # The joystick-lost landing stops the motors at supervisor.landed_height_m: the
            # simulator may judge the drop from there a crash. The vehicle is carried back
            # after each sortie, so the next flies all the same.
            rospy.logwarn("soak_sim: the simulated vehicle touched down too fast %d times: %s",
                          len(self.crashes), "; ".join(self.crashes[:5]))
        print("soak_sim: RSS [kB] every %.0f s: %s" % (
            self.sample_period, " ".join(str(s[1]) for s in self.samples)))
        self.assertGreaterEqual(len(sorties), 2, "fewer than two sorties flown")
        for i, modes in enumerate(sorties):
            names = [m for m, _ in modes]
            self.assertIn("ARMED", names, "sortie %d never armed: %s" % (i, modes))
            self.assertEqual(names[-1], "DISARMED", "sortie %d: %s" % (i, modes))
            self.assertNotIn("EMERGENCY", names, "sortie %d: %s" % (i, modes))
            self.assertGreater(failsafes(modes, "joystick"), 0, "sortie %d: %s" % (i, modes))
        self.assertEqual(self.watch.bad_cmds, [], "unsafe commands were published")
        self.assertLessEqual(growth, self.max_growth_kb,
                             "rectifier_node grew by %d kB after its first sortie" % growth)


if __name__ == "__main__":
    rostest.rosrun("cbf_teleop", "soak_sim", SoakSim)
