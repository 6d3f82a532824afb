#!/usr/bin/env python3
"""A second station's publishers on this station's inputs: another mocap bridge on `pose` and
another gamepad driver on `joy`, as when two stations share one ROS master by mistake.

`~publish` (std_msgs/String) says which to run: "pose", "joy", "pose joy" or "" (none). The pose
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
        self.pose_pub = rospy.Publisher("pose", PoseStamped, queue_size=10)
        self.joy_pub = rospy.Publisher("joy", Joy, queue_size=10)
        self.lock = threading.Lock()
        self.what = set()
        rospy.Subscriber("~publish", String, self.on_publish)
        threading.Thread(target=self.run, daemon=True).start()

    def on_publish(self, msg):
        with self.lock:
            self.what = set(msg.data.split())

    def run(self):
        k = 0
        while not rospy.is_shutdown():
            with self.lock:
                what = set(self.what)
            try:
                self.publish(what, k)
            except rospy.ROSException:  # shutting down
                break
            k += 1
            time.sleep(0.01)

    def publish(self, what, k):
        if "pose" in what:
            pose = PoseStamped()
            pose.header.stamp = rospy.Time.now()
            pose.header.frame_id = "world"
            pose.pose.position.x = self.offset[0]
            pose.pose.position.y = self.offset[1]
            pose.pose.position.z = 0.8 + self.offset[2]
            pose.pose.orientation.w = 1.0
            self.pose_pub.publish(pose)
        if "joy" in what and k % 2 == 0:
            joy = Joy(axes=[0.0] * 8, buttons=[0] * 11)
            joy.header.stamp = rospy.Time.now()
            self.joy_pub.publish(joy)


if __name__ == "__main__":
    rospy.init_node("station2")
    Standin()
    rospy.spin()
