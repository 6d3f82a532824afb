#!/usr/bin/env python3
"""rostest: rectifier_node refuses bad parameter files at start-up with every error by key."""
import os
import subprocess
import unittest

import roslib.packages
import rospkg
import rosparam
import rospy
import rostest

PKG = rospkg.RosPack().get_path("cbf_teleop")


def config(name):
    return os.path.join(PKG, "config", name)


def fixture(name):
    return os.path.join(PKG, "test", "ros", "fixtures", name)


NODE = roslib.packages.find_node("cbf_teleop", "rectifier_node")[0]

GOOD = [config("crazyflie2.yaml"), config("rectifier.yaml"), config("joystick/xbox360.yaml"),
        config("scenarios/box.yaml")]


class BadParams(unittest.TestCase):
    def run_node(self, namespace, files, overrides=None):
        for f in files:
            for params, ns in rosparam.load_file(f, default_namespace=namespace):
                rosparam.upload_params(ns, params)
        for key, value in (overrides or {}).items():
            rospy.set_param(namespace + "/" + key, value)
        node = subprocess.run(
            [NODE, "__name:=" + namespace.strip("/")],
            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, timeout=60, text=True)
        return node.returncode, node.stdout

    def test_good_files_are_accepted(self):
        # The same files as launch/rectifier.launch: the node starts (killed after a moment).
        for f in GOOD:
            for params, ns in rosparam.load_file(f, default_namespace="/good"):
                rosparam.upload_params(ns, params)
        node = subprocess.Popen([NODE, "__name:=good"],
                                stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        try:
            out, _ = node.communicate(timeout=5)
            self.fail("the node exited with good parameters:\n" + out)
        except subprocess.TimeoutExpired:
            node.terminate()
            node.communicate(timeout=10)

    def test_bad_vehicle_names_each_key(self):
        code, out = self.run_node("/bad_vehicle",
                                  GOOD[1:] + [fixture("bad_vehicle.yaml")])
        self.assertNotEqual(code, 0, out)
        for key in ("vehicle.mass_kg", "vehicle.mass_g", "vehicle.thrust_map.c0_n",
                    "vehicle.max_tilt_deg"):
            self.assertIn(key, out)

    def test_bad_scenario_names_each_key(self):
        code, out = self.run_node("/bad_scenario", GOOD[:3] + [fixture("bad_scenario.yaml")])
        self.assertNotEqual(code, 0, out)
        self.assertIn("box.max_m", out)
        self.assertIn("tube.outer_radius_m", out)
        self.assertIn("constraints[2].type", out)

    def test_invalid_emergency_service_name_is_refused_at_start_up(self):
        # Resolving it only when B is pressed threw ros::InvalidNameException in the loop
        # (SIGABRT mid-flight); now it is a configuration error.
        code, out = self.run_node("/bad_service", GOOD,
                                  {"node/emergency_service": "9 lives!"})
        self.assertNotEqual(code, 0, out)
        self.assertIn("node.emergency_service", out)

    def test_overflowing_joystick_index_is_refused_at_start_up(self):
        # 2147483647 overflowed 1 + max(index) and segfaulted at the first joy message.
        code, out = self.run_node("/bad_index", GOOD,
                                  {"joystick/roll_axis": 2147483647,
                                   "joystick/emergency_button": 2147483647})
        self.assertNotEqual(code, 0, out)
        self.assertIn("joystick.roll_axis", out)
        self.assertIn("joystick.emergency_button", out)

    def test_stamp_lead_at_or_above_the_gap_is_refused(self):
        # A pose accepted that far ahead would restart the filter.
        code, out = self.run_node("/bad_lead", GOOD, {"estimator/max_stamp_lead_s": 0.3,
                                                      "estimator/max_gap_s": 0.3})
        self.assertNotEqual(code, 0, out)
        self.assertIn("estimator.max_stamp_lead_s: must be below max_gap_s", out)

    def test_stale_parameter_does_not_fill_in_a_deleted_key(self):
        # A previous run on this roscore left vehicle/mass_kg; rectifier.launch clears the
        # node's namespace first (clear_params), so the file's missing key is reported.
        rosparam.upload_params("/rectifier_node/vehicle/mass_kg", 0.033)
        launch = subprocess.run(
            ["roslaunch", os.path.join(PKG, "launch", "rectifier.launch"),
             "vehicle_file:=" + fixture("vehicle_without_mass.yaml")],
            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, timeout=60, text=True)
        self.assertIn("vehicle.mass_kg: required", launch.stdout)
        self.assertFalse(rospy.has_param("/rectifier_node/vehicle/mass_kg"))

    def test_missing_files_name_the_sections(self):
        code, out = self.run_node("/nothing", [])
        self.assertNotEqual(code, 0, out)
        for key in ("vehicle", "rectifier", "scenario", "supervisor", "joystick", "node"):
            self.assertIn(key + ": required", out)


if __name__ == "__main__":
    rospy.init_node("bad_params_test", anonymous=True)
    rostest.rosrun("cbf_teleop", "bad_params", BadParams)
