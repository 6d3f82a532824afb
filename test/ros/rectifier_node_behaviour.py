#!/usr/bin/env python3
"""rostest: rectifier_node as flight software, driven by synthetic `joy` and `pose`.

Timing-tolerant: every check waits for a condition (with a generous timeout) instead of
assuming when a message arrives, so a loaded 2-core machine does not make it flaky."""
import math
import time
import unittest

import rospy
import rostest
from cbf_teleop.msg import RectifierStatus
from geometry_msgs.msg import Twist

import fault_inputs as fi
from fault_inputs import ARM, DISARM, EMERGENCY, MAX_TILT_DEG, PWM_MAX


class RectifierNodeBehaviour(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("rectifier_node_behaviour")
        cls.status = None
        cls.cmd = None
        cls.modes = []
        rospy.Subscriber("rectifier_node/status", RectifierStatus, cls.on_status)
        rospy.Subscriber("cmd_vel", Twist, cls.on_cmd)
        cls.inputs = fi.Inputs()

    @classmethod
    def on_status(cls, msg):
        cls.status = msg
        if not cls.modes or cls.modes[-1] != msg.mode_name:
            cls.modes.append(msg.mode_name)

    @classmethod
    def on_cmd(cls, msg):
        cls.cmd = msg

    def wait_for(self, predicate, timeout=10.0, what=""):
        end = time.time() + timeout
        while time.time() < end and not rospy.is_shutdown():
            if self.status is not None and predicate(self.status):
                return self.status
            time.sleep(0.02)
        self.fail("timed out waiting for %s; last status: mode %s (%s)" % (
            what, self.status.mode_name if self.status else None,
            self.status.reason if self.status else None))

    def sticks(self, **sticks):
        self.inputs.sticks(**sticks)

    def press(self, button, **sticks):
        fi.press(self.inputs, button, **sticks)

    def arm(self, **sticks):
        self.press(ARM, **sticks)
        return self.wait_for(lambda s: s.mode_name == "ARMED", what="ARMED")

    def disarm(self):
        self.press(DISARM)
        self.wait_for(lambda s: s.mode_name == "DISARMED", what="DISARMED")

    def setUp(self):
        self.inputs.set(position=[0.0, 0.0, 0.8], velocity=[0.0, 0.0, 0.0], pose_hook=None,
                        joy_hook=None)
        self.sticks()
        self.wait_for(lambda s: s.pose_age_s < 0.1, what="a fresh pose")
        if self.status.mode_name != "DISARMED" and self.status.mode_name != "EMERGENCY":
            self.disarm()

    def test_0_the_timer_does_not_step_again_between_poses_but_does_when_they_stop(self):
        # trigger: pose (the default): a step per pose (~90 Hz here), not one per pose and one
        # per 100 Hz timer tick as well (that would be ~2 steps per pose; trigger: timer makes
        # ~1.1 per pose).
        a = self.wait_for(lambda s: True, what="a status")
        time.sleep(2.0)
        b = self.status
        poses, ticks = b.poses_fused - a.poses_fused, b.tick - a.tick
        self.assertGreater(poses, 20, "poses stopped reaching the node")
        self.assertLessEqual(ticks, 1.25 * poses + 5, "%d steps for %d poses" % (ticks, poses))
        # No poses: the timer is the heartbeat (every other 100 Hz tick, 1.5 periods apart).
        self.inputs.set(pose_hook=fi.drop)
        time.sleep(0.3)
        c = self.status
        time.sleep(1.0)
        d = self.status
        self.inputs.set(pose_hook=None)
        self.assertEqual(d.poses_fused, c.poses_fused)
        self.assertGreater(d.tick - c.tick, 20, "the node went silent without poses")

    def test_1_starts_disarmed_with_zero_thrust(self):
        s = self.wait_for(lambda s: True, what="a status")
        self.assertEqual(s.mode_name, "DISARMED")
        self.assertIsNotNone(self.cmd)
        self.assertEqual(self.cmd.linear.z, 0.0)

    def test_2_arming_refused_with_thrust_stick_up(self):
        self.press(ARM, thrust=0.5)
        s = self.wait_for(lambda s: "thrust" in s.reason.lower() or s.mode_name == "ARMED",
                          what="arming refused")
        self.assertEqual(s.mode_name, "DISARMED", s.reason)

    def test_3_safe_input_passes_bit_for_bit(self):
        self.arm()
        thrust_stick = fi.HOVER_STICK
        self.sticks(roll=0.1, pitch=0.2, thrust=thrust_stick)
        # The thrust ramps after arming (supervisor.arm_thrust_slew_pwm_per_s): wait for it.
        s = self.wait_for(lambda s: abs(s.pilot_pitch_rad - math.radians(0.2 * MAX_TILT_DEG)) < 1e-4 and
                          abs(s.pilot_thrust_pwm - thrust_stick * PWM_MAX) < 1.0,
                          what="the pilot's pitch and thrust")
        self.assertFalse(s.overridden, s.reason)
        time.sleep(0.2)
        cmd = self.cmd
        # What crazyflie_demo would send for the same sticks: pitch = axis4 * 30, etc.
        self.assertAlmostEqual(cmd.linear.x, 0.2 * MAX_TILT_DEG, places=4)
        self.assertAlmostEqual(cmd.linear.y, 0.1 * MAX_TILT_DEG, places=4)
        self.assertAlmostEqual(cmd.linear.z, thrust_stick * PWM_MAX, delta=1.0)
        # Bit for bit: the command sent is the pilot's command the status reports.
        s = self.status
        self.assertEqual(s.pitch_rad, s.pilot_pitch_rad)
        self.assertEqual(s.roll_rad, s.pilot_roll_rad)
        self.assertEqual(s.thrust_pwm, s.pilot_thrust_pwm)
        self.disarm()

    def test_4_push_toward_wall_is_reduced_in_that_axis_only(self):
        self.arm()
        self.sticks(roll=0.0, pitch=1.0, thrust=fi.HOVER_STICK)
        self.inputs.set(position=[0.85, 0.0, 0.8], velocity=[1.0, 0.0, 0.0])
        s = self.wait_for(lambda s: s.overridden and any(
            c.name == "box/x_max" and c.active for c in s.constraints), what="box/x_max active")
        self.assertLess(s.pitch_rad, s.pilot_pitch_rad)
        self.assertAlmostEqual(s.roll_rad, s.pilot_roll_rad, places=6)
        self.inputs.set(position=[0.0, 0.0, 0.8], velocity=[0.0, 0.0, 0.0])
        self.disarm()

    def test_5_takeoff_from_the_floor_into_the_box(self):
        self.inputs.set(position=[0.0, 0.0, 0.0])
        self.wait_for(lambda s: s.position.z < 0.05, what="on the floor")
        self.arm()
        self.sticks(thrust=0.8)
        s = self.wait_for(lambda s: s.thrust_pwm > 0.0, what="thrust")
        floor = [c for c in s.constraints if c.name == "box/z_min"][0]
        self.assertFalse(floor.engaged)  # below the box: not yet enforced
        self.assertEqual(s.thrust_pwm, s.pilot_thrust_pwm)  # full climb allowed
        self.inputs.set(velocity=[0.0, 0.0, 1.0])  # climb through the floor of the box
        s = self.wait_for(lambda s: s.position.z > 0.7, what="inside the box")
        floor = [c for c in s.constraints if c.name == "box/z_min"][0]
        self.assertTrue(floor.engaged)
        self.inputs.set(velocity=[0.0, 0.0, 0.0], position=[0.0, 0.0, 0.8])
        self.disarm()

    def test_6_pose_lost_starts_the_descent_then_disarms(self):
        self.arm(thrust=-1.0)
        self.sticks(thrust=fi.HOVER_STICK)
        self.inputs.set(pose_hook=fi.drop)
        s = self.wait_for(lambda s: s.mode_name == "FAILSAFE", what="FAILSAFE")
        self.assertIn("pose", s.reason.lower())
        # The landing flies the learned vehicle: it brakes what velocity the model holds and
        # tilts against the learned disturbance, never beyond supervisor.landing_max_tilt_deg.
        for angle in (s.roll_rad, s.pitch_rad):
            self.assertTrue(math.isfinite(angle))
            self.assertLessEqual(abs(angle), math.radians(20.0) + 1e-9)
        self.assertGreater(s.thrust_pwm, 0.0)  # controlled descent, not a drop
        self.wait_for(lambda s: s.mode_name == "DISARMED", timeout=15.0, what="DISARMED")
        self.assertEqual(self.cmd.linear.z, 0.0)
        self.inputs.set(pose_hook=None)

    def test_7_joystick_lost_holds_height(self):
        self.arm()
        self.sticks(thrust=fi.HOVER_STICK)
        time.sleep(0.3)
        self.inputs.set(joy_hook=fi.drop)
        s = self.wait_for(lambda s: s.mode_name == "FAILSAFE", what="FAILSAFE")
        self.assertIn("joystick", s.reason.lower())
        self.assertEqual(s.roll_rad, 0.0)
        self.assertGreater(s.thrust_pwm, 0.0)
        self.inputs.set(joy_hook=None)
        self.wait_for(lambda s: s.mode_name == "ARMED", what="ARMED again")
        self.disarm()

    def test_8_invalid_joystick_is_rejected(self):
        self.arm()
        self.sticks(thrust=fi.HOVER_STICK)
        self.inputs.set(axes=[0.0, float("nan")] + [0.0] * 6)
        s = self.wait_for(lambda s: s.mode_name == "FAILSAFE", what="joystick lost")
        self.assertIn("joystick", s.reason.lower())
        for value in (s.roll_rad, s.pitch_rad, s.thrust_pwm):
            self.assertTrue(math.isfinite(value))
        self.sticks()
        self.inputs.set(joy_hook=None)
        self.disarm()

    def test_9_emergency_latches_zero_thrust(self):
        self.arm()
        self.sticks(thrust=fi.HOVER_STICK)
        self.press(EMERGENCY, thrust=fi.HOVER_STICK)
        s = self.wait_for(lambda s: s.mode_name == "EMERGENCY", what="EMERGENCY")
        time.sleep(0.2)
        self.assertEqual(self.cmd.linear.z, 0.0)
        self.press(ARM)
        time.sleep(0.5)
        self.assertEqual(self.status.mode_name, "EMERGENCY")


if __name__ == "__main__":
    rostest.rosrun("cbf_teleop", "rectifier_node_behaviour", RectifierNodeBehaviour)
