#!/usr/bin/env python3
"""A stand-in for the ROS `joy` driver with a gamepad whose sticks the test holds.

Like joy_node (ros1 branch, default_trig_val false): it drops the kernel's initial axis
positions (js_event INIT), so every axis reads 0.0 until it first moves, whatever the physical
stick does; buttons are reported as they are. It publishes `joy` at 50 Hz (autorepeat_rate).
The physical pad is set on `~physical` (sensor_msgs/Joy: axes and buttons), starting from
~initial_axes (e.g. the thrust stick held at 60 %) and no button pressed."""
import threading

import rospy
from sensor_msgs.msg import Joy


class Standin:
    def __init__(self):
        self.initial = [float(a) for a in rospy.get_param("~initial_axes", [0.0] * 8)]
        self.physical_axes = list(self.initial)
        self.physical_buttons = [0] * 11
        self.moved = [False] * len(self.initial)
        self.lock = threading.Lock()
        self.pub = rospy.Publisher("joy", Joy, queue_size=10)
        rospy.Subscriber("~physical", Joy, self.on_physical)
        rospy.Timer(rospy.Duration(0.02), self.on_timer)

    def on_physical(self, msg):
        with self.lock:
            for i, a in enumerate(msg.axes[:len(self.physical_axes)]):
                if abs(a - self.physical_axes[i]) > 1e-6:  # float32 on the wire
                    self.moved[i] = True  # the first real event for this axis
                self.physical_axes[i] = a
            self.physical_buttons = list(msg.buttons[:11]) + [0] * (11 - len(msg.buttons[:11]))

    def on_timer(self, _):
        msg = Joy()
        msg.header.stamp = rospy.Time.now()
        with self.lock:
            msg.axes = [a if m else 0.0 for a, m in zip(self.physical_axes, self.moved)]
            msg.buttons = list(self.physical_buttons)
        self.pub.publish(msg)


if __name__ == "__main__":
    rospy.init_node("joy")
    Standin()
    rospy.spin()
