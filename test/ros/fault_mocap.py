#!/usr/bin/env python3
"""rostest: rectifier_node under mocap faults (doc/safety.md, "Modes and failsafes", "Faults").

Each test flies the node ARMED on a synthetic hovering vehicle, injects one fault into `pose`
and checks the documented behaviour, that no non-finite or out-of-range command was ever
published, and that the node still serves (and arms) afterwards."""
import copy
import math
import time

import rospy
import rostest

import fault_inputs as fi


class FaultMocap(fi.FaultCase):
    NODE_NAME = "fault_mocap"

    def stays_armed(self, mark, seconds, what):
        time.sleep(seconds)
        modes = self.watch.modes_since(mark)
        self.assertEqual(set(modes), {"ARMED"}, "%s: modes %s" % (what, self.watch.modes[-4:]))

    def assert_pose_lost_then_rearmable(self, mark):
        # The pose-lost landing on the model: the synthetic vehicle hovered at rest, so it stays
        # level, with thrust (a landing, not a drop), until the model is down and touchdown_wait_s
        # has passed.
        s = self.watch.wait_for(self, lambda s: s.mode_name == "FAILSAFE", what="FAILSAFE")
        self.assertIn("pose lost, landing", s.reason)
        self.assertLess(max(abs(s.roll_rad), abs(s.pitch_rad)), math.radians(5.0))
        self.assertGreater(s.thrust_pwm, 0.0)
        self.watch.wait_for(self, lambda s: s.mode_name == "DISARMED", timeout=20.0,
                            what="DISARMED after the landing")
        self.inputs.normal()
        self.watch.wait_for(self, lambda s: abs(s.pose_age_s) < 0.1, what="a fresh pose")
        fi.arm(self, self.inputs, self.watch)
        fi.disarm(self, self.inputs, self.watch)

    # One pose stamped 1 h ahead used to move the step clock 1 h ahead and
    # freeze it there (endless failsafe, re-arming refused until restart); one stamped further
    # ahead than pose_timeout_s (0.8 s with the shipped 0.5 s) forced a needless descent. Both
    # are now rejected ("stamp ahead of the clock").
    def test_1_a_pose_stamped_an_hour_ahead_is_rejected(self):
        mark = self.fly()
        self.inputs.set(pose_hook=fi.once(
            lambda m: [setattr(m.header, "stamp", m.header.stamp + rospy.Duration(3600.0)) or m]))
        self.stays_armed(mark, 3.0, "1 h ahead")
        self.assertLess(abs(self.watch.status.pose_age_s), 0.5)
        fi.disarm(self, self.inputs, self.watch)
        fi.arm(self, self.inputs, self.watch)  # re-arming is not refused
        self.watch.check_serving(self)

    def test_2_a_pose_stamped_0_8_s_ahead_does_not_force_a_descent(self):
        mark = self.fly()
        self.inputs.set(pose_hook=fi.once(
            lambda m: [setattr(m.header, "stamp", m.header.stamp + rospy.Duration(0.8)) or m]))
        self.stays_armed(mark, 2.0, "0.8 s ahead")
        self.watch.check_serving(self)

    def test_3_mocap_clock_skew(self):
        # Within max_stamp_lead_s (0.15 s) ahead, or a few ms behind: flies as usual.
        for skew_s in (0.02, -0.02):
            self.inputs.set(pose_hook=lambda m, d=rospy.Duration(skew_s): [
                setattr(m.header, "stamp", m.header.stamp + d) or m])
            mark = self.fly()
            self.stays_armed(mark, 1.0, "skew %+.2f s" % skew_s)
            fi.disarm(self, self.inputs, self.watch)
        # 0.3 s ahead: every pose is rejected, the pose is lost: arming is refused...
        self.inputs.set(pose_hook=lambda m: [
            setattr(m.header, "stamp", m.header.stamp + rospy.Duration(0.3)) or m])
        self.watch.wait_for(self, lambda s: s.pose_age_s > 0.5, what="the pose going stale")
        fi.press(self.inputs, fi.ARM)
        s = self.watch.wait_for(self, lambda s: "arm refused" in s.reason, what="arm refused")
        self.assertIn("pose", s.reason)
        self.assertEqual(s.mode_name, "DISARMED")
        # ... and skew that starts in flight is a lost pose (the landing on the model).
        self.inputs.normal()
        self.watch.wait_for(self, lambda s: abs(s.pose_age_s) < 0.1, what="a fresh pose")
        mark = self.fly()
        self.inputs.set(pose_hook=lambda m: [
            setattr(m.header, "stamp", m.header.stamp + rospy.Duration(0.3)) or m])
        self.assert_pose_lost_then_rearmable(mark)
        self.watch.check_serving(self)

    def test_4_frozen_driver_repeating_one_message(self):
        # The same message (stamp and all) again and again: "stamp not newer", the pose is lost.
        mark = self.fly()
        self.inputs.set(pose_hook=fi.frozen())
        self.assert_pose_lost_then_rearmable(mark)
        self.watch.check_serving(self)

    def test_5_dropout(self):
        mark = self.fly()
        self.inputs.set(pose_hook=lambda m: [])
        self.assert_pose_lost_then_rearmable(mark)
        self.watch.check_serving(self)

    def test_6_single_bad_frames_are_rejected_and_flight_goes_on(self):
        # A 100 m jump, a NaN position, a NaN and a zero quaternion, a zero stamp, an old stamp:
        # each rejected alone, the next good pose is fused, the vehicle stays ARMED.
        def jump(m):
            m.pose.position.x += 100.0
            return [m]

        def nan_position(m):
            m.pose.position.z = float("nan")
            return [m]

        def nan_quaternion(m):
            m.pose.orientation.x = float("nan")
            return [m]

        def zero_quaternion(m):
            m.pose.orientation.w = 0.0
            return [m]

        def zero_stamp(m):
            m.header.stamp = rospy.Time(0)
            return [m]

        def old_stamp(m):
            m.header.stamp -= rospy.Duration(0.5)
            return [m]

        mark = self.fly()
        for fault in (jump, nan_position, nan_quaternion, zero_quaternion, zero_stamp, old_stamp):
            self.inputs.set(pose_hook=fi.once(fault))
            self.stays_armed(mark, 0.4, fault.__name__)
        self.watch.check_serving(self)

    def test_7_reordered_stamps(self):
        # Pairs swapped (the older one arrives second and is rejected as not newer): half the
        # poses are fused, at 50 Hz, well within pose_timeout_s.
        held = []

        def swap(m):
            if not held:
                held.append(copy.deepcopy(m))
                return []
            first = held.pop()
            return [m, first]

        mark = self.fly()
        self.inputs.set(pose_hook=swap)
        self.stays_armed(mark, 2.0, "reordered")
        self.watch.check_serving(self)

    def test_8_persistent_nan_is_a_lost_pose(self):
        mark = self.fly()
        self.inputs.set(pose_hook=lambda m: [setattr(m.pose.position, "x", math.nan) or m])
        self.assert_pose_lost_then_rearmable(mark)
        self.watch.check_serving(self)


    def test_9_bursty_mocap_with_correct_stamps_never_fails_safe(self):
        # A driver that delivers its poses ten at a time every 100 ms, each stamped when it was
        # captured: between bursts the newest pose ages to the burst period, the node coasts on
        # the model and never begins the pose-lost landing (the failsafe follows the stamps' age,
        # pose_timeout_s, not the 100 ms between arrivals).
        held = []

        def bursts(m):
            held.append(copy.deepcopy(m))
            if len(held) < 10:
                return []
            out = list(held)
            del held[:]
            return out

        mark = self.fly()
        self.inputs.set(pose_hook=bursts)
        self.stays_armed(mark, 5.0, "bursts of ten poses every 100 ms")
        self.watch.check_serving(self)

    def test_10_orientation_jumps_every_other_frame_are_rejected(self):
        # Every other frame with the yaw turned by 180 degrees, or the body upside down: the
        # orientation gate rejects those, the node flies on the others, and the yaw it maps the
        # sticks with and the yaw rate it sends stay where they were (the yaw hold once
        # commanded 0 and -90 deg/s in turn).
        for name, q in (("yaw flipped", (0.0, 0.0, 1.0, 0.0)), ("upside down", (1.0, 0.0, 0.0, 0.0))):
            count = [0]

            def flip(m, q=q):
                count[0] += 1
                if count[0] % 2:
                    o = m.pose.orientation
                    o.x, o.y, o.z, o.w = q
                return [m]

            mark = self.fly()
            worst = {"yaw": 0.0, "tilt": 0.0, "yaw_rate": 0.0}

            def record(s):
                if s.mode_name == "ARMED":
                    worst["yaw"] = max(worst["yaw"], abs(s.yaw_rad))
                    worst["tilt"] = max(worst["tilt"], abs(s.tilt_rad))
                    worst["yaw_rate"] = max(worst["yaw_rate"], abs(s.yaw_rate_radps))

            listener = self.watch.listen(record)
            self.inputs.set(pose_hook=flip)
            self.stays_armed(mark, 2.0, name)
            self.watch.unlisten(listener)
            self.assertLess(worst["yaw"], 1e-3, name)
            self.assertLess(worst["tilt"], 1e-3, name)
            self.assertLess(worst["yaw_rate"], math.radians(1.0), name)
            fi.disarm(self, self.inputs, self.watch)
        self.watch.check_serving(self)


if __name__ == "__main__":
    rostest.rosrun("cbf_teleop", "fault_mocap", FaultMocap)
