"""Shared by the fault-injection rostests (test/ros/fault_*.py): a synthetic mocap and gamepad
whose messages a test can corrupt, and a watch on everything rectifier_node publishes.

Timing-tolerant like rectifier_node_behaviour.py: a check waits for a condition with a generous
timeout instead of assuming when a message arrives, so a loaded 2-core machine is not a failure.
"""
import copy
import math
import threading
import time
import unittest

import rospy
from cbf_teleop.msg import RectifierStatus
from geometry_msgs.msg import PoseStamped, Twist
from sensor_msgs.msg import Joy

# config/joystick/xbox360.yaml
ROLL_AXIS, PITCH_AXIS, YAW_AXIS, THRUST_AXIS = 3, 4, 0, 1
ARM, DISARM, EMERGENCY = 7, 6, 1
NUM_AXES, NUM_BUTTONS = 8, 11
PWM_MAX = 60000.0
MAX_TILT_DEG = 30.0  # config/crazyflie2.yaml vehicle.max_tilt_deg
MAX_YAW_RATE_DPS = 200.0  # config/joystick/xbox360.yaml (the yaw hold's limit is lower)
HOVER_STICK = 41800.0 / PWM_MAX  # ~hover PWM of 33 g by eq. (13)


class Inputs:
    """Publishes `pose` at 100 Hz and `joy` at 50 Hz from a background thread; the position
    moves at `velocity` [m/s] (wall-clock time).

    pose_hook(msg) and joy_hook(msg), when set, get each message about to be sent and return the
    list of messages to send instead ([] drops it, see drop()): the faults are written as hooks."""

    def __init__(self, clock=None):
        self.pose_pub = rospy.Publisher("pose", PoseStamped, queue_size=10)
        self.joy_pub = rospy.Publisher("joy", Joy, queue_size=10)
        self.clock = clock or rospy.Time.now
        self.lock = threading.Lock()
        self.position = [0.0, 0.0, 0.8]
        self.velocity = [0.0, 0.0, 0.0]
        self.axes = [0.0] * NUM_AXES
        self.buttons = [0] * NUM_BUTTONS
        self.pose_hook = None
        self.joy_hook = None
        self.running = True
        self.thread = threading.Thread(target=self.run, daemon=True)
        self.thread.start()

    def set(self, **kw):
        with self.lock:
            for k, v in kw.items():
                setattr(self, k, v)

    def sticks(self, roll=0.0, pitch=0.0, yaw=0.0, thrust=-1.0, buttons=()):
        axes = [0.0] * NUM_AXES
        axes[ROLL_AXIS] = -roll  # roll = -axis3 * 30 deg
        axes[PITCH_AXIS] = pitch
        axes[YAW_AXIS] = yaw
        axes[THRUST_AXIS] = thrust
        b = [0] * NUM_BUTTONS
        for i in buttons:
            b[i] = 1
        self.set(axes=axes, buttons=b)

    def normal(self):
        """No faults, the vehicle hovering still at 0.8 m, sticks centred and thrust low."""
        self.set(pose_hook=None, joy_hook=None, position=[0.0, 0.0, 0.8], velocity=[0.0, 0.0, 0.0])
        self.sticks()

    def run(self):
        k = 0
        last = time.time()
        while self.running and not rospy.is_shutdown():
            time.sleep(0.01)
            wall = time.time()
            dt, last = wall - last, wall
            with self.lock:
                self.position = [p + v * dt for p, v in zip(self.position, self.velocity)]
                now = self.clock()
                pose = PoseStamped()
                pose.header.stamp = now
                pose.header.frame_id = "world"
                pose.pose.position.x, pose.pose.position.y, pose.pose.position.z = self.position
                pose.pose.orientation.w = 1.0
                joy = Joy()
                joy.header.stamp = now
                joy.axes = list(self.axes)
                joy.buttons = list(self.buttons)
                pose_hook, joy_hook = self.pose_hook, self.joy_hook
            try:
                for msg in (pose_hook(pose) if pose_hook else [pose]):
                    self.pose_pub.publish(msg)
                if k % 2 == 0:
                    for msg in (joy_hook(joy) if joy_hook else [joy]):
                        self.joy_pub.publish(msg)
            except rospy.ROSException:  # shutting down
                break
            k += 1


def drop(msg):
    """A hook that sends nothing (a silent driver)."""
    return []


def frozen():
    """A pose hook that repeats the first message it sees, stamp and all (a frozen driver)."""
    held = []

    def hook(msg):
        if not held:
            held.append(copy.deepcopy(msg))
        return [held[0]]
    return hook


def once(change):
    """A hook that applies change(msg) (returning the messages to send) to the next message
    only, then lets messages through untouched."""
    done = []

    def hook(msg):
        if done:
            return [msg]
        done.append(True)
        return change(msg)
    return hook


def command_problems(cmd):
    """Why a cmd_vel is not a command the vehicle may be sent ([] if it is one)."""
    problems = []
    values = (cmd.linear.x, cmd.linear.y, cmd.linear.z, cmd.angular.z)
    if not all(math.isfinite(v) for v in values):
        problems.append("non-finite %s" % (values,))
        return problems
    if not 0.0 <= cmd.linear.z <= PWM_MAX:
        problems.append("thrust %.1f PWM outside [0, %.0f]" % (cmd.linear.z, PWM_MAX))
    for name, v in (("pitch", cmd.linear.x), ("roll", cmd.linear.y)):
        if abs(v) > MAX_TILT_DEG + 1e-6:
            problems.append("%s %.3f deg beyond %.0f" % (name, v, MAX_TILT_DEG))
    if abs(cmd.angular.z) > MAX_YAW_RATE_DPS + 1e-6:
        problems.append("yaw rate %.3f deg/s beyond %.0f" % (cmd.angular.z, MAX_YAW_RATE_DPS))
    return problems


class Watch:
    """Every status and cmd_vel of rectifier_node: the modes it went through, and each command
    that was non-finite or out of range."""

    def __init__(self):
        self.lock = threading.Lock()
        self.status = None
        self.statuses = 0
        self.cmds = 0
        self.last_cmd = None
        self.bad_cmds = []
        self.modes = []  # (mode_name, reason) each time it changes
        self.listeners = []  # each called with every status (add with listen())
        rospy.Subscriber("rectifier_node/status", RectifierStatus, self.on_status)
        rospy.Subscriber("cmd_vel", Twist, self.on_cmd)

    def on_status(self, msg):
        with self.lock:
            self.status = msg
            self.statuses += 1
            if not self.modes or self.modes[-1] != (msg.mode_name, msg.reason):
                self.modes.append((msg.mode_name, msg.reason))
            for listener in self.listeners:
                listener(msg)

    def listen(self, listener):
        """Calls listener(status) for every status from now on; returns it for unlisten()."""
        with self.lock:
            self.listeners.append(listener)
        return listener

    def unlisten(self, listener):
        with self.lock:
            self.listeners.remove(listener)

    def on_cmd(self, msg):
        with self.lock:
            self.cmds += 1
            self.last_cmd = msg
            problems = command_problems(msg)
            if problems:
                self.bad_cmds.append(problems)

    def mark(self):
        """Where the mode history stands now (for modes_since())."""
        with self.lock:
            return len(self.modes)

    def modes_since(self, mark):
        with self.lock:
            return [m for m, _ in self.modes[max(0, mark - 1):]]

    def wait_for(self, test, predicate, timeout=10.0, what=""):
        end = time.time() + timeout
        while time.time() < end and not rospy.is_shutdown():
            s = self.status
            if s is not None and predicate(s):
                return s
            time.sleep(0.02)
        s = self.status
        test.fail("timed out after %.0f s waiting for %s; last status: %s (%s)" % (
            timeout, what, s.mode_name if s else None, s.reason if s else None))

    def check_serving(self, test):
        """Still publishing: more status and cmd_vel messages within a generous window, and no
        bad command ever."""
        statuses, cmds = self.statuses, self.cmds
        end = time.time() + 5.0
        while time.time() < end and (self.statuses < statuses + 10 or self.cmds < cmds + 10):
            time.sleep(0.05)
        test.assertGreaterEqual(self.statuses, statuses + 10, "status stopped")
        test.assertGreaterEqual(self.cmds, cmds + 10, "cmd_vel stopped")
        test.assertEqual(self.bad_cmds, [], "unsafe commands were published")


def press(inputs, button, **sticks):
    """Released, pressed, released: several 50 Hz joy messages each."""
    inputs.sticks(**sticks)
    time.sleep(0.2)
    inputs.sticks(buttons=(button,), **sticks)
    time.sleep(0.3)
    inputs.sticks(**sticks)
    time.sleep(0.1)


def arm(test, inputs, watch):
    press(inputs, ARM)
    return watch.wait_for(test, lambda s: s.mode_name == "ARMED", what="ARMED")


def disarm(test, inputs, watch):
    press(inputs, DISARM)
    watch.wait_for(test, lambda s: s.mode_name == "DISARMED", what="DISARMED")


def settle(test, inputs, watch):
    """Back to normal inputs, a fresh pose and DISARMED (as each test starts)."""
    inputs.normal()
    watch.wait_for(test, lambda s: abs(s.pose_age_s) < 0.1 and s.mode_name != "FAILSAFE",
                   timeout=15.0, what="a fresh pose and no failsafe")
    if watch.status.mode_name == "ARMED":
        disarm(test, inputs, watch)


class FaultCase(unittest.TestCase):
    """A rostest case on the synthetic mocap and gamepad, as rospy node NODE_NAME: every test
    starts settled (DISARMED, inputs normal) and leaves the inputs normal."""

    NODE_NAME = None

    @classmethod
    def setUpClass(cls):
        rospy.init_node(cls.NODE_NAME)
        cls.watch = Watch()
        cls.inputs = Inputs()

    def setUp(self):
        settle(self, self.inputs, self.watch)

    def tearDown(self):
        self.inputs.normal()

    def fly(self):
        """Arms and hovers; the watch mark from then on."""
        arm(self, self.inputs, self.watch)
        self.inputs.sticks(thrust=HOVER_STICK)
        time.sleep(0.3)
        return self.watch.mark()
