#!/usr/bin/env python3
"""A stand-in for crazyflie_ros' crazyflie_server with one vehicle, as flight-day tests need it.

Like the real server with a vehicle that is switched on late: it subscribes to `cmd_vel` only
~connect_after_s after it starts (crazyflie_add succeeds late), forwards every command it
receives to `~forwarded` (what the vehicle gets; the real server sends one radio setpoint per
message and repeats nothing), publishes `rssi` at 100 Hz while linked (the real one does on
every radio ack with enable_logging), and offers `emergency` (std_srvs/Empty) that answers only
after ~emergency_delay_s (the real one answers only once connected). `~link` (std_msgs/Bool)
drops or restores the link at run time (the driver dying and coming back).

~setup_s > 0 adds the real server's connection set-up (log TOC, parameter TOC, memories; about a
second with TOC caches, several on a first connection): from the moment it subscribes to
`cmd_vel` it keeps only the latest command (its callback queue holds one and is served only
after "Ready"), publishes `rssi` during the set-up as the unpatched server does unless
~rssi_during_setup is false (scripts/get_drivers.sh's patch), and answers `update_params` only
after it; at "Ready" it forwards 100 zero setpoints (the thrust-lock release), then the command it
kept, then every command it receives."""
import threading
import time

import rospy
from cbf_teleop.srv import UpdateParams, UpdateParamsResponse
from geometry_msgs.msg import Twist
from std_msgs.msg import Bool, Float32, Int32
from std_srvs.srv import Empty, EmptyResponse


class Standin:
    def __init__(self):
        self.connect_after_s = rospy.get_param("~connect_after_s", 3.0)
        self.emergency_delay_s = rospy.get_param("~emergency_delay_s", 3.0)
        self.setup_s = rospy.get_param("~setup_s", 0.0)
        self.rssi_during_setup = rospy.get_param("~rssi_during_setup", True)
        self.forwarded = rospy.Publisher("~forwarded", Twist, queue_size=1000)
        self.emergencies = rospy.Publisher("~emergency_calls", Int32, queue_size=10, latch=True)
        self.rssi = rospy.Publisher("rssi", Float32, queue_size=10)
        self.lock = threading.Lock()
        self.sub = None
        self.ready = threading.Event()
        self.queued = None
        self.calls = 0
        rospy.Service("emergency", Empty, self.on_emergency)
        rospy.Service("update_params", UpdateParams, self.on_update_params)
        rospy.Subscriber("~link", Bool, self.on_link)
        rospy.Timer(rospy.Duration(self.connect_after_s), lambda _: self.set_link(True),
                    oneshot=True)
        rospy.Timer(rospy.Duration(0.01), self.on_timer)

    def set_link(self, up):
        with self.lock:
            if up and self.sub is None:
                self.sub = rospy.Subscriber("cmd_vel", Twist, self.on_cmd, queue_size=1,
                                            tcp_nodelay=True)
                rospy.loginfo("standin: linked, subscribed to cmd_vel")
                if self.setup_s > 0.0:
                    self.ready.clear()
                    threading.Thread(target=self.set_up, daemon=True).start()
                else:
                    self.ready.set()
            elif not up and self.sub is not None:
                self.sub.unregister()
                self.sub = None
                rospy.loginfo("standin: link lost, unsubscribed from cmd_vel")

    def on_link(self, msg):
        self.set_link(msg.data)

    def set_up(self):
        time.sleep(self.setup_s)
        with self.lock:
            for _ in range(100):
                self.forwarded.publish(Twist())
            if self.queued is not None:
                self.forwarded.publish(self.queued)
            self.ready.set()
        rospy.loginfo("standin: Ready")

    def on_cmd(self, msg):
        with self.lock:
            if self.ready.is_set():
                self.forwarded.publish(msg)
            else:
                self.queued = msg

    def on_timer(self, _):
        with self.lock:
            linked = self.sub is not None
        if linked and (self.ready.is_set() or self.rssi_during_setup):
            self.rssi.publish(Float32(-40.0))

    def on_emergency(self, _):
        self.calls += 1
        self.emergencies.publish(Int32(self.calls))
        time.sleep(self.emergency_delay_s)
        return EmptyResponse()

    def on_update_params(self, _):
        # The real server serves its vehicle's services from the loop that starts at "Ready".
        while not self.ready.wait(0.05):
            if rospy.is_shutdown():
                return None
        return UpdateParamsResponse()


if __name__ == "__main__":
    rospy.init_node("crazyflie_server_standin")
    Standin()
    rospy.spin()
