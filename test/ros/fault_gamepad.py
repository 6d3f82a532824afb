#!/usr/bin/env python3
"""rostest: rectifier_node under gamepad faults (doc/safety.md, "Modes and failsafes", "Faults").

A gamepad unplugged, NaN and short axis arrays, stuck buttons, and B or Back in a message whose
axes are invalid. Each test checks the documented behaviour, that no non-finite or out-of-range
command was ever published, and that the node still serves afterwards. The emergency latches
until restart, so the test that presses B runs last."""
import time

import rostest

import fault_inputs as fi


def nan_axes(msg):
    msg.axes[fi.THRUST_AXIS] = float("nan")
    return [msg]


class FaultGamepad(fi.FaultCase):
    NODE_NAME = "fault_gamepad"

    def test_1_unplugged_holds_then_lands_and_disarms(self):
        self.fly()
        self.inputs.set(joy_hook=lambda m: [])
        s = self.watch.wait_for(self, lambda s: s.mode_name == "FAILSAFE", what="FAILSAFE")
        self.assertIn("joystick lost, holding height", s.reason)
        self.assertEqual((s.roll_rad, s.pitch_rad), (0.0, 0.0))
        self.assertGreater(s.thrust_pwm, 0.0)
        self.watch.wait_for(self, lambda s: "descending" in s.reason, what="the descent")
        self.inputs.set(position=[0.0, 0.0, 0.05])  # the vehicle reaches the floor
        s = self.watch.wait_for(self, lambda s: s.mode_name == "DISARMED", what="landed")
        self.assertEqual(self.watch.last_cmd.linear.z, 0.0)
        self.inputs.normal()  # plugged in again: it arms as usual
        self.watch.wait_for(self, lambda s: s.joy_age_s < 0.2, what="the gamepad back")
        fi.arm(self, self.inputs, self.watch)
        self.watch.check_serving(self)

    def test_2_short_and_nan_axes_are_a_lost_gamepad_until_they_are_good_again(self):
        def short(msg):
            msg.axes = msg.axes[:3]  # the mapping needs 5
            return [msg]

        def empty(msg):
            msg.axes, msg.buttons = [], []
            return [msg]

        for fault in (short, empty, nan_axes):
            self.fly()
            self.inputs.set(joy_hook=fault)
            s = self.watch.wait_for(self, lambda s: s.mode_name == "FAILSAFE",
                                    what="FAILSAFE (%s)" % fault.__name__)
            self.assertIn("joystick", s.reason)
            self.inputs.set(joy_hook=None)  # good again within the hold: armed again
            self.watch.wait_for(self, lambda s: s.mode_name == "ARMED",
                                what="ARMED again (%s)" % fault.__name__)
            fi.disarm(self, self.inputs, self.watch)
        self.watch.check_serving(self)

    def test_3_stuck_start_arms_once_and_never_again_by_itself(self):
        # Held in flight, Start changes nothing; disarmed with it still held, the node stays
        # DISARMED (arming needs a press: an edge). fault_restart covers Start held from boot.
        self.fly()
        mark = self.watch.mark()
        self.inputs.sticks(thrust=fi.HOVER_STICK, buttons=(fi.ARM,))
        time.sleep(1.0)
        self.assertEqual(set(self.watch.modes_since(mark)), {"ARMED"})
        self.inputs.sticks(buttons=(fi.ARM, fi.DISARM))
        self.watch.wait_for(self, lambda s: s.mode_name == "DISARMED", what="DISARMED")
        self.inputs.sticks(buttons=(fi.ARM,))
        mark = self.watch.mark()
        time.sleep(1.0)
        self.assertEqual(set(self.watch.modes_since(mark)), {"DISARMED"})
        self.watch.check_serving(self)

    def test_4_stuck_back_refuses_arming(self):
        self.inputs.sticks(buttons=(fi.DISARM,))
        time.sleep(0.3)
        self.inputs.sticks(buttons=(fi.DISARM, fi.ARM))
        s = self.watch.wait_for(self, lambda s: "arm refused" in s.reason, what="arm refused")
        self.assertIn("disarm button held", s.reason)
        self.assertEqual(s.mode_name, "DISARMED")
        self.watch.check_serving(self)

    # B and Back in a message whose axes are invalid were dropped with it; the
    # emergency then waited for the joystick-lost landing.
    def test_5_back_in_a_message_with_nan_axes_disarms_at_once(self):
        self.fly()
        self.inputs.set(joy_hook=nan_axes)
        self.inputs.sticks(thrust=fi.HOVER_STICK, buttons=(fi.DISARM,))
        s = self.watch.wait_for(self, lambda s: s.mode_name != "ARMED", what="leaving ARMED")
        # Straight to DISARMED (the joystick-lost hold lasts 2 s and would show first).
        s = self.watch.wait_for(self, lambda s: s.mode_name == "DISARMED", timeout=1.5,
                                what="DISARMED by Back")
        self.assertIn("disarm", s.reason)
        self.watch.check_serving(self)

    def test_9_b_in_a_message_with_nan_axes_is_an_emergency(self):
        self.fly()
        self.inputs.set(joy_hook=nan_axes)
        self.inputs.sticks(thrust=fi.HOVER_STICK, buttons=(fi.EMERGENCY,))
        self.watch.wait_for(self, lambda s: s.mode_name == "EMERGENCY", timeout=1.5,
                            what="EMERGENCY from B")
        time.sleep(0.2)
        self.assertEqual(self.watch.last_cmd.linear.z, 0.0)
        self.inputs.normal()
        fi.press(self.inputs, fi.ARM)
        time.sleep(0.5)
        self.assertEqual(self.watch.status.mode_name, "EMERGENCY")  # latched
        self.watch.check_serving(self)


if __name__ == "__main__":
    rostest.rosrun("cbf_teleop", "fault_gamepad", FaultGamepad)
