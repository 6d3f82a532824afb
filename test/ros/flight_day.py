#!/usr/bin/env python3
"""rostests of what goes wrong on a flight day, against stand-ins of crazyflie_server and joy.

  flight_day.py late_link | joy_zero_axes | shutdown_zero | rosnode_kill_zero | missing_driver |
                late_emergency | slow_setup | two_sources | changed_parameters |
                rumble_off

What the vehicle would get is what crazyflie_server_standin forwards (~forwarded); this process
never subscribes to cmd_vel itself, since a subscriber is what the rectifier takes for the link.
Every check waits for a condition with a generous timeout, and timing bars are far from the
values they separate (a loaded 2-core machine must not make them flaky). The newer
RectifierStatus fields are read with getattr, so the same file runs against a build without them
(and shows each case failing there)."""
import os
import signal
import sys
import threading
import time
import unittest
import xmlrpc.client

import rosgraph
import rosnode
import rospy
import rostest
from cbf_teleop.msg import RectifierStatus
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from geometry_msgs.msg import PoseStamped, Twist
from sensor_msgs.msg import Joy, JoyFeedbackArray
from std_msgs.msg import Bool, String

THRUST_AXIS, START, BACK, B = 1, 7, 6, 1  # config/joystick/xbox360.yaml
PWM_MAX = 60000.0
SLEW_PWM_PER_S = 120000.0  # config/rectifier.yaml supervisor.arm_thrust_slew_pwm_per_s
DEADBAND_PWM = 1000.0


class Flight:
    """Mocap, the gamepad's physical sticks, and what comes back."""

    def __init__(self):
        self.lock = threading.Lock()
        self.statuses = []   # (wall receive time, RectifierStatus)
        self.forwarded = []  # (wall receive time, Twist)
        self.diagnostics = []
        self.feedback = []   # (wall receive time, [rumble intensity of each motor])
        # The pad as it is when the gamepad driver opens it (joy_standin's ~initial_axes).
        self.axes = [float(a) for a in rospy.get_param("/joy/initial_axes", [0.0] * 8)]
        self.buttons = [0] * 11
        self.z = 0.8  # the vehicle's height [m]
        self.pose_on = True
        self.pose_pub = rospy.Publisher("pose", PoseStamped, queue_size=10)
        self.pad_pub = rospy.Publisher("joy/physical", Joy, queue_size=10)
        self.link_pub = rospy.Publisher("crazyflie_server_standin/link", Bool, queue_size=1,
                                        latch=True)
        rospy.Subscriber("rectifier_node/status", RectifierStatus, self.on_status,
                         queue_size=1000)
        rospy.Subscriber("crazyflie_server_standin/forwarded", Twist, self.on_forwarded,
                         queue_size=1000)
        rospy.Subscriber("/diagnostics", DiagnosticArray, self.on_diagnostics)
        rospy.Subscriber("joy/set_feedback", JoyFeedbackArray, self.on_feedback, queue_size=1000)
        threading.Thread(target=self.run, daemon=True).start()

    def on_status(self, msg):
        with self.lock:
            self.statuses.append((time.time(), msg))

    def on_forwarded(self, msg):
        with self.lock:
            self.forwarded.append((time.time(), msg))

    def on_diagnostics(self, msg):
        with self.lock:
            self.diagnostics.extend(msg.status)

    def on_feedback(self, msg):
        with self.lock:
            self.feedback.append((time.time(), [f.intensity for f in msg.array]))

    def run(self):
        k = 0
        while not rospy.is_shutdown():
            pose = PoseStamped()
            pose.header.stamp = rospy.Time.now()
            pose.header.frame_id = "world"
            pose.pose.position.z = self.z
            pose.pose.orientation.w = 1.0
            try:
                if self.pose_on:
                    self.pose_pub.publish(pose)
                if k % 5 == 0:
                    with self.lock:
                        pad = Joy(axes=list(self.axes), buttons=list(self.buttons))
                    self.pad_pub.publish(pad)
            except rospy.ROSException:  # shutting down
                break
            k += 1
            time.sleep(0.01)

    def stick(self, thrust):
        with self.lock:
            self.axes[THRUST_AXIS] = thrust

    def press(self, button):
        time.sleep(0.2)
        with self.lock:
            self.buttons[button] = 1
        time.sleep(0.4)
        with self.lock:
            self.buttons[button] = 0
        time.sleep(0.2)

    def status(self):
        with self.lock:
            return self.statuses[-1][1] if self.statuses else None

    def forwarded_since(self, t):
        with self.lock:
            return [m for (s, m) in self.forwarded if s >= t]

    def feedback_since(self, t):
        with self.lock:
            return [levels for (s, levels) in self.feedback if s >= t]

    def rumbling(self):
        with self.lock:
            return bool(self.feedback) and max(self.feedback[-1][1]) > 0.0

    def statuses_since(self, t):
        with self.lock:
            return [m for (s, m) in self.statuses if s >= t]

    def diagnostics_errors(self):
        with self.lock:
            return " | ".join(d.message for d in self.diagnostics
                              if d.level == DiagnosticStatus.ERROR)


class FlightDay(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("flight_day")
        cls.f = Flight()

    def wait_for(self, predicate, timeout=20.0, what=""):
        end = time.time() + timeout
        while time.time() < end and not rospy.is_shutdown():
            s = self.f.status()
            if s is not None and predicate(s):
                return s
            time.sleep(0.02)
        s = self.f.status()
        self.fail("timed out waiting for %s; last status: %s (%s)" % (
            what, s.mode_name if s else None, s.reason if s else None))

    def wait_until(self, condition, timeout=20.0, what=""):
        end = time.time() + timeout
        while time.time() < end and not rospy.is_shutdown():
            if condition():
                return
            time.sleep(0.02)
        self.fail("timed out waiting for " + what)

    def ready(self):
        return self.wait_for(lambda s: s.pose_age_s < 0.1 and s.mode_name == "DISARMED",
                             what="DISARMED with a fresh pose")

    def arm(self):
        self.f.stick(-1.0)  # the thrust stick at its bottom, seen by the gamepad driver
        time.sleep(0.3)
        self.f.press(START)
        return self.wait_for(lambda s: s.mode_name == "ARMED", what="ARMED")

    def start_pressed_low(self):
        """The thrust stick at its bottom, Start pressed; the status half a second later."""
        self.f.stick(-1.0)
        time.sleep(0.3)
        self.f.press(START)
        time.sleep(0.5)
        return self.f.status()

    def assert_slewed(self, statuses, field, up_to_pwm=float("inf")):
        """`field` of consecutive statuses rises no faster than the post-arm slew, until it first
        exceeds up_to_pwm."""
        for a, b in zip(statuses, statuses[1:]):
            dt = (b.header.stamp - a.header.stamp).to_sec()
            rise = getattr(b, field) - getattr(a, field)
            self.assertLessEqual(rise, SLEW_PWM_PER_S * dt + DEADBAND_PWM + 1.0,
                                 "%s jumped %.0f -> %.0f in %.3f s" % (
                                     field, getattr(a, field), getattr(b, field), dt))
            if getattr(b, field) > up_to_pwm:
                break

    def linked(self):
        self.wait_until(lambda: len(self.f.forwarded_since(0.0)) > 0, what="the driver's link")

    # Armed with no vehicle, then a late connection flew the armed command.
    def test_late_link(self):
        self.ready()
        s = self.start_pressed_low()
        self.assertEqual(s.mode_name, "DISARMED", "armed with nobody on cmd_vel: " + s.reason)
        self.assertIn("no link", s.reason)
        self.f.stick(0.6)  # 36000 PWM if it were armed
        self.linked()
        time.sleep(1.0)
        thrusts = [m.linear.z for m in self.f.forwarded_since(0.0)]
        self.assertGreater(len(thrusts), 20)
        self.assertEqual(max(thrusts), 0.0, "the late link was fed thrust")
        # A link lost while ARMED is a failsafe; the link coming back gets zero.
        self.arm()
        self.f.stick(0.7)
        self.wait_until(lambda: any(m.linear.z > 20000.0 for m in self.f.forwarded_since(0.0)),
                        what="flying thrust forwarded")
        self.f.link_pub.publish(Bool(False))
        s = self.wait_for(lambda s: s.mode_name == "FAILSAFE", what="FAILSAFE")
        self.assertIn("link", s.reason)
        time.sleep(0.5)
        t_back = time.time()
        self.f.link_pub.publish(Bool(True))
        self.wait_until(lambda: len(self.f.forwarded_since(t_back)) > 20, what="the link back")
        self.assertEqual(self.f.status().mode_name, "DISARMED")
        self.assertEqual(max(m.linear.z for m in self.f.forwarded_since(t_back)), 0.0)

    # Joy reports 0.0 for an axis until it moves; a stick held at 60 % armed.
    def test_joy_zero_axes(self):
        self.ready()
        self.linked()
        self.f.stick(0.6)  # as held since the pad opened: joy still reports 0.0
        self.f.press(START)
        time.sleep(0.5)
        s = self.f.status()
        self.assertEqual(s.mode_name, "DISARMED", "armed on joy's made-up 0.0: " + s.reason)
        self.assertIn("bottom", s.reason)
        t_move = time.time()
        self.f.stick(0.61)  # the first tiny movement: joy reports the real value from now on
        time.sleep(1.0)
        self.assertEqual(max(m.linear.z for m in self.f.forwarded_since(t_move)), 0.0)
        # Armed properly, the thrust ramps: no step jumps from 0 to cruise.
        self.f.stick(-1.0)
        time.sleep(0.3)
        self.f.stick(0.0)
        time.sleep(0.3)
        self.f.press(START)
        armed = self.wait_for(lambda s: s.mode_name == "ARMED", what="ARMED")
        self.f.stick(0.6)
        # The pilot's thrust as the rectifier gets it (its own output may add thrust: the pose
        # is 0.8 m up, above the box's floor).
        self.wait_for(lambda s: s.pilot_thrust_pwm > 35000.0, what="the pilot's cruise thrust")
        with self.f.lock:
            flying = [m for (_, m) in self.f.statuses if m.header.stamp >= armed.header.stamp]
        self.assert_slewed(flying, "pilot_thrust_pwm")

    def stop_rectifier(self, stop):
        """Stops the rectifier with stop(pid) and waits for it to exit."""
        master = rosgraph.Master("/flight_day")
        api = master.lookupNode("/rectifier_node")
        pid = xmlrpc.client.ServerProxy(api).getPid("/flight_day")[2]
        stop(pid)

        def gone():
            try:
                os.kill(pid, 0)
                return False
            except OSError:
                return True
        self.wait_until(gone, timeout=20.0, what="the rectifier to exit")
        time.sleep(0.5)

    def shutdown_leaves_zero(self, stop):
        """Flies, stops the rectifier with stop(pid), checks what the vehicle was left with."""
        self.ready()
        self.linked()
        self.arm()
        self.f.stick(0.7)
        self.wait_until(lambda: any(m.linear.z > 30000.0 for m in self.f.forwarded_since(0.0)),
                        what="flying thrust forwarded")
        t_kill = time.time()
        self.stop_rectifier(stop)
        after = self.f.forwarded_since(t_kill)
        self.assertTrue(after, "nothing reached the vehicle after the stop")
        self.assertEqual(after[-1].linear.z, 0.0, "the vehicle keeps %.0f PWM" % after[-1].linear.z)
        self.assertGreaterEqual(sum(1 for m in after if m.linear.z == 0.0), 10)

    # Nothing sent zero thrust when the rectifier stopped (Ctrl-C, roslaunch stop).
    def test_shutdown_zero(self):
        self.shutdown_leaves_zero(lambda pid: os.kill(pid, signal.SIGINT))

    # The same through the master's shutdown call.
    def test_rosnode_kill_zero(self):
        self.shutdown_leaves_zero(lambda pid: rosnode.kill_nodes(["/rectifier_node"]))

    # A missing driver was nearly invisible.
    def test_missing_driver(self):
        s = self.ready()
        time.sleep(2.0)  # a diagnostics period and a status with the not-ready reason
        s = self.f.status()
        self.assertIn("no link", s.reason)
        self.assertIn("no subscriber", getattr(s, "link_state", ""))
        with self.f.lock:
            errors = [d.message for d in self.f.diagnostics if d.level == DiagnosticStatus.ERROR]
        text = " | ".join(errors)
        self.assertIn("no link", text)
        self.assertIn("no service", text)
        self.assertIn("gamepad", text)  # joy's 0.0 is not a real reading yet

    # The emergency call blocked the control loop until the driver answered.
    def test_late_emergency(self):
        self.ready()
        self.linked()
        self.arm()
        self.f.stick(0.7)
        time.sleep(0.5)
        t_press = time.time()
        self.f.press(B)
        self.wait_for(lambda s: s.mode_name == "EMERGENCY", what="EMERGENCY")
        time.sleep(4.0)  # the stand-in answers after 3 s
        with self.f.lock:
            times = [t for (t, _) in self.f.statuses if t >= t_press]
            last = self.f.statuses[-1][1]
        gaps = [b - a for a, b in zip(times, times[1:])]
        self.assertGreater(len(times), 100)
        self.assertLess(max(gaps), 0.5, "the loop stalled %.2f s in the emergency call" %
                        max(gaps))
        self.assertEqual(last.thrust_pwm, 0.0)
        self.assertEqual(max(m.linear.z for m in self.f.forwarded_since(time.time() - 3.0)), 0.0)
        self.assertEqual(getattr(last, "emergency_call", "answered"), "answered")

    # The pad kept rumbling after a disarm or after the rectifier stopped: joy replays the last
    # feedback it got until it gets another. Full thrust 3 cm below the box's ceiling: the
    # rectifier holds the pilot back, so the pad rumbles, at the disarm and at the stop (SIGINT).
    def test_rumble_off(self):
        self.f.z = 0.97
        self.ready()
        self.linked()
        for stop in ("disarm", "SIGINT"):
            self.arm()
            self.f.stick(1.0)
            self.wait_until(self.f.rumbling, what="the pad to rumble while overridden")
            time.sleep(1.0)  # a rumble kept up for a while (refreshed)
            self.assertTrue(self.f.rumbling(), "the rumble stopped while still overridden")
            t_stop = time.time()
            if stop == "disarm":
                self.f.press(BACK)
                self.wait_for(lambda s: s.mode_name == "DISARMED", what="DISARMED")
                time.sleep(1.0)
            else:
                self.stop_rectifier(lambda pid: os.kill(pid, signal.SIGINT))
            after = self.f.feedback_since(t_stop)
            self.assertTrue(after, "no feedback after the " + stop)
            self.assertEqual(after[-1], [0.0, 0.0], "the pad keeps rumbling after the " + stop)

    # A driver that subscribes to cmd_vel and publishes rssi while it is still connecting
    # (crazyflie_server before "Ready") is no link: arming waits for it, it gets zero until then,
    # and the first thrust it forwards comes through the post-arm slew.
    def test_slow_setup(self):
        self.f.z = 0.02  # on the floor, below the box: no barrier adds thrust at take-off
        self.ready()
        s = self.wait_for(lambda s: s.link_cmd_subscribers >= 1 and s.link_message_age_s < 0.5,
                          what="cmd_vel subscribed and rssi flowing (the driver connecting)")
        self.assertEqual(self.f.forwarded_since(0.0), [], "the stand-in forwarded before Ready")
        s = self.start_pressed_low()
        self.assertEqual(s.mode_name, "DISARMED", "armed while the driver connects: " + s.reason)
        self.assertIn("connecting", s.reason)
        self.f.stick(0.6)  # the pilot waits at 60 %: 36000 PWM if it were armed
        self.linked()  # "Ready": 100 zeros, then what the driver queued
        time.sleep(1.0)
        self.assertEqual(max(m.linear.z for m in self.f.forwarded_since(0.0)), 0.0,
                         "the driver forwarded thrust at Ready")
        s = self.wait_for(lambda s: s.link_state == "present", what="the link present")
        # Armed on the ready driver: the first thrust it forwards is a small step of the slew.
        t_arm = time.time()
        armed = self.arm()
        self.f.stick(0.6)
        self.wait_until(lambda: any(m.linear.z > 30000.0 for m in self.f.forwarded_since(t_arm)),
                        what="cruise thrust forwarded")
        first = next(m.linear.z for m in self.f.forwarded_since(t_arm) if m.linear.z > 0.0)
        self.assertLess(first, 15000.0, "the first thrust forwarded after Ready: %.0f PWM" % first)
        flying = [m for m in self.f.statuses_since(t_arm) if m.header.stamp >= armed.header.stamp]
        self.assert_slewed(flying, "thrust_pwm", up_to_pwm=30000.0)
        # The driver restarts in flight: the link-lost failsafe; the new connection is not a link
        # until it has answered again (the probe is asked anew), and all it forwards at its Ready
        # is zero.
        self.f.link_pub.publish(Bool(False))
        self.wait_for(lambda s: s.mode_name == "FAILSAFE", what="FAILSAFE")
        time.sleep(0.5)
        t_relink = time.time()
        self.f.link_pub.publish(Bool(True))
        s = self.wait_for(lambda s: s.link_cmd_subscribers >= 1 and "connecting" in s.link_state,
                          what="the new connection setting up")
        self.assertFalse(s.link_ready)
        self.wait_until(lambda: len(self.f.forwarded_since(t_relink)) >= 100, timeout=30.0,
                        what="the second Ready")
        s = self.wait_for(lambda s: s.link_state == "present", what="the link present again")
        self.assertEqual(s.mode_name, "DISARMED")
        self.assertEqual(max(m.linear.z for m in self.f.forwarded_since(t_relink)), 0.0,
                         "the restarted driver forwarded thrust")

    # Two publishers on one input: refused at arming by name; one appearing in flight is an
    # ERROR and ignored (the flight stays on the publishers it was armed on); losing the armed-on
    # one is a failsafe, never a hand-over.
    def test_two_sources(self):
        self.ready()
        self.linked()
        second = rospy.Publisher("station2/publish", String, queue_size=1, latch=True)
        second.publish(String("pose"))
        self.wait_for(lambda s: len(getattr(s, "pose_publishers", ())) == 2,
                      what="two publishers on pose")
        s = self.start_pressed_low()
        self.assertEqual(s.mode_name, "DISARMED", "armed with two mocap bridges: " + s.reason)
        self.assertIn("more than one publisher on pose", s.reason)
        self.assertIn("/station2", s.reason)
        self.assertIn("/flight_day", s.reason)
        self.wait_until(lambda: "several publishers on pose" in self.f.diagnostics_errors(),
                        what="the diagnostics naming them")
        second.publish(String(""))
        self.wait_for(lambda s: len(s.pose_publishers) == 1, what="one pose publisher again")
        self.arm()
        self.f.stick(0.6)
        self.wait_for(lambda s: not s.thrust_slew_limited and s.pilot_thrust_pwm > 35000.0,
                      what="the pilot's cruise thrust")
        t_second = time.time()
        second.publish(String("pose joy"))  # the other station starts while this one flies
        s = self.wait_for(lambda s: "/station2" in s.ignored_publishers,
                          what="the newcomer reported")
        self.assertEqual(s.mode_name, "ARMED")
        self.assertIn("ERROR", s.reason)
        self.assertEqual(s.pose_source, rospy.get_name())
        self.assertEqual(s.joy_source, "/joy")
        time.sleep(2.0)
        seen = self.f.statuses_since(t_second)
        self.assertGreater(len(seen), 50)
        self.assertEqual({m.mode_name for m in seen}, {"ARMED"})
        # Neither the other bridge's pose (0.5 m off) nor the idle pad's zero thrust is flown.
        self.assertLess(max(abs(m.position.x) for m in seen), 0.05)
        self.assertGreater(min(m.pilot_thrust_pwm for m in seen), 35000.0)
        self.wait_until(lambda: "/station2" in self.f.diagnostics_errors(),
                        what="the diagnostics naming the newcomer")
        # The bridge the flight was armed on goes: the failsafe, never the newcomer's pose.
        self.f.pose_on = False
        s = self.wait_for(lambda s: s.mode_name == "FAILSAFE", what="FAILSAFE")
        self.assertIn("pose lost", s.reason)

    # Parameters edited while the rectifier was down, then flown by its respawn.
    def test_changed_parameters(self):
        self.ready()
        self.linked()
        key = "/rectifier_node/scenario/constraints"
        launched = rospy.get_param(key)
        wide = [dict(c) for c in launched]
        wide[0]["max_m"] = [6.0, 6.0, 1.0]  # a 6 m box
        rospy.set_param(key, wide)
        s = self.respawn()
        self.assertIn("scenario.constraints[0].max_m[0]", getattr(s, "changed_parameters", []))
        self.assertIn("parameters changed", s.reason)
        s = self.start_pressed_low()
        self.assertEqual(s.mode_name, "DISARMED", "armed on a 6 m box: " + s.reason)
        self.assertIn("parameters changed", s.reason)
        self.wait_until(lambda: "scenario.constraints[0].max_m[0]" in self.f.diagnostics_errors(),
                        what="the diagnostics naming the key")
        # The values of the launch back: the next respawn may fly.
        rospy.set_param(key, launched)
        s = self.respawn()
        self.assertEqual(list(s.changed_parameters), [])
        self.arm()

    def respawn(self):
        """Kills rectifier_node, waits for roslaunch to start it again, returns its first status
        with a fresh pose."""
        with self.f.lock:
            ticks = self.f.statuses[-1][1].tick
        t_kill = time.time()
        rosnode.kill_nodes(["/rectifier_node"])
        self.wait_until(lambda: any(m.tick < ticks for m in self.f.statuses_since(t_kill)),
                        timeout=60.0, what="the respawned rectifier_node")
        return self.wait_for(lambda s: s.tick < ticks and s.pose_age_s < 0.1,
                             what="the respawned node with a fresh pose")


if __name__ == "__main__":
    CASE = [a for a in rospy.myargv(sys.argv)[1:] if not a.startswith("--")][0]
    rostest.rosrun("cbf_teleop", "flight_day_" + CASE, "__main__.FlightDay.test_" + CASE)
