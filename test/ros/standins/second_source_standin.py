#!/usr/bin/env python3
"""A second station's publishers on this station's inputs: another mocap bridge on `pose` and
another gamepad driver on `joy`, as when two stations share one ROS master by mistake.

`~publish` (std_msgs/String) says which to run: "pose", "joy", "pose joy" or "" (none); each is
advertised only while it runs (a connected publisher refuses arming too). The pose
is ~offset_m away from the vehicle's (0, 0, 0.8) at 100 Hz; the gamepad is at rest (every axis
0.0, no button) at 50 Hz, like joy with an untouched pad."""
import threading
import time

import rospy
from geometry_msgs.msg import PoseStamped
from sensor_msgs.msg import Joy
from std_msgs.msg import String


class Standin:
    def __init__(self):
        self.offset = [float(v) for v in rospy.get_param("~offset_m", [0.5, 0.0, 0.0])]
        self.pose_pub = None  # advertised only while it runs: a connected publisher counts too
        self.joy_pub = None
        self.lock = threading.Lock()
        self.what = set()
        rospy.Subscriber("~publish", String, self.on_publish)
        threading.Thread(target=self.run, daemon=True).start()

    def on_publish(self, msg):
        with self.lock:
            self.what = set(msg.data.split())
            if "pose" in self.what and self.pose_pub is None:
                self.pose_pub = rospy.Publisher("pose", PoseStamped, queue_size=10)
            if "pose" not in self.what and self.pose_pub is not None:
                self.pose_pub.unregister()
                self.pose_pub = None
            if "joy" in self.what and self.joy_pub is None:
                self.joy_pub = rospy.Publisher("joy", Joy, queue_size=10)
            if "joy" not in self.what and self.joy_pub is not None:
                self.joy_pub.unregister()
                self.joy_pub = None

    def run(self):
        k = 0
        while not rospy.is_shutdown():
            try:
                with self.lock:
                    self.publish(k)
            except rospy.ROSException:  # shutting down
                break
            k += 1
            time.sleep(0.01)

    def publish(self, k):
        if self.pose_pub is not None:
            pose = PoseStamped()
            pose.header.stamp = rospy.Time.now()
            pose.header.frame_id = "world"
            pose.pose.position.x = self.offset[0]
            pose.pose.position.y = self.offset[1]
            pose.pose.position.z = 0.8 + self.offset[2]
            pose.pose.orientation.w = 1.0
            self.pose_pub.publish(pose)
        if self.joy_pub is not None and k % 2 == 0:
            joy = Joy(axes=[0.0] * 8, buttons=[0] * 11)
            joy.header.stamp = rospy.Time.now()
            self.joy_pub.publish(joy)


if __name__ == "__main__":
    rospy.init_node("station2")
    Standin()
    rospy.spin()
