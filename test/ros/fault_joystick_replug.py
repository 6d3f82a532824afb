#!/usr/bin/env python3
"""rostest: a gamepad replugged with Start held, read by this package's joystick_node.

The gamepad is a FIFO at joystick_node's device path into which this test writes Linux joystick
events (struct js_event): plugging it in writes the JS_EVENT_INIT burst the kernel sends when a
device is opened (every axis and button as it is, Start held too); unplugging closes it (end of
file, as ENODEV is for a real device). The reconnected pad's held Start must not arm: arming
needs a 0 -> 1 change seen from the reconnected pad (FlightSupervisor policy (g), and
joystick_node's reconnect_silence_s makes the rectifier see the replug as a new gamepad)."""
import os
import struct
import threading
import time
import unittest

import rospy
import rostest
from geometry_msgs.msg import PoseStamped

import fault_inputs as fi

JS_EVENT_BUTTON, JS_EVENT_AXIS, JS_EVENT_INIT = 0x01, 0x02, 0x80


class Pad:
    """The gamepad behind joystick_node's device path."""

    def __init__(self, path):
        self.path = path
        self.fd = None
        self.axes = [0] * fi.NUM_AXES
        self.axes[fi.THRUST_AXIS] = 32767  # the thrust stick at its bottom (Linux: down is +)
        self.buttons = [0] * fi.NUM_BUTTONS

    def event(self, kind, number, value):
        os.write(self.fd, struct.pack("<IhBB", int(time.time() * 1000) & 0xFFFFFFFF, value, kind,
                                      number))

    def plug(self):
        os.mkfifo(self.path)
        # Read and write: a writer that never blocks, and keeps what it wrote until it is read.
        self.fd = os.open(self.path, os.O_RDWR | os.O_NONBLOCK)
        for i, v in enumerate(self.axes):
            self.event(JS_EVENT_AXIS | JS_EVENT_INIT, i, v)
        for i, v in enumerate(self.buttons):
            self.event(JS_EVENT_BUTTON | JS_EVENT_INIT, i, v)

    def unplug(self):
        os.close(self.fd)
        os.unlink(self.path)
        self.fd = None

    def button(self, number, value):
        self.buttons[number] = value
        self.event(JS_EVENT_BUTTON, number, value)

    def press(self, number):
        self.button(number, 1)
        time.sleep(0.3)
        self.button(number, 0)
        time.sleep(0.2)


class Mocap:
    """The vehicle hovering at 0.8 m, at 100 Hz."""

    def __init__(self):
        self.pub = rospy.Publisher("pose", PoseStamped, queue_size=10)
        threading.Thread(target=self.run, daemon=True).start()

    def run(self):
        while not rospy.is_shutdown():
            pose = PoseStamped()
            pose.header.stamp = rospy.Time.now()
            pose.header.frame_id = "world"
            pose.pose.position.z = 0.8
            pose.pose.orientation.w = 1.0
            try:
                self.pub.publish(pose)
            except rospy.ROSException:  # shutting down
                break
            time.sleep(0.01)


class FaultJoystickReplug(unittest.TestCase):
    def test_start_held_through_a_replug_does_not_arm(self):
        rospy.init_node("fault_joystick_replug")
        watch = fi.Watch()
        Mocap()
        pad = Pad(rospy.get_param("/joystick_node/dev"))
        pad.plug()
        try:
            watch.wait_for(self, lambda s: s.mode_name == "DISARMED" and s.not_ready == "",
                           timeout=30.0, what="ready to arm")
            pad.press(fi.ARM)
            watch.wait_for(self, lambda s: s.mode_name == "ARMED", what="ARMED")
            pad.press(fi.DISARM)
            watch.wait_for(self, lambda s: s.mode_name == "DISARMED", what="DISARMED")

            pad.unplug()
            watch.wait_for(self, lambda s: s.joy_age_s > 1.0, what="the gamepad lost")
            time.sleep(0.5)
            pad.buttons[fi.ARM] = 1  # plugged in again with Start held
            pad.plug()
            mark = watch.mark()
            watch.wait_for(self, lambda s: s.joy_age_s < 0.2, timeout=15.0,
                           what="the replugged gamepad")
            time.sleep(2.0)
            self.assertEqual(set(watch.modes_since(mark)), {"DISARMED"},
                             "modes after the replug: %s" % watch.modes[-4:])
            # Released and pressed on the reconnected pad: that is an arm press.
            pad.button(fi.ARM, 0)
            time.sleep(0.3)
            pad.press(fi.ARM)
            watch.wait_for(self, lambda s: s.mode_name == "ARMED", what="ARMED on a real press")
            watch.check_serving(self)
        finally:
            if pad.fd is not None:
                pad.unplug()


if __name__ == "__main__":
    rostest.rosrun("cbf_teleop", "fault_joystick_replug", FaultJoystickReplug)
