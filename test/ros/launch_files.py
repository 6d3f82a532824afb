#!/usr/bin/env python3
"""rostest: every launch file of the package parses and names the nodes it should."""
import os
import subprocess
import unittest
from xml.etree import ElementTree

import rospkg
import rostest
import yaml

PKG = rospkg.RosPack().get_path("cbf_teleop")


def nodes(launch, *args):
    out = subprocess.run(["roslaunch", "--nodes", os.path.join(PKG, "launch", launch)] + list(args),
                         stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, timeout=60)
    return out.returncode, out.stdout


class LaunchFiles(unittest.TestCase):
    def check(self, launch, expected, *args):
        code, out = nodes(launch, *args)
        self.assertEqual(code, 0, "%s %s:\n%s" % (launch, " ".join(args), out))
        for node in expected:
            self.assertIn(node, out, "%s %s" % (launch, " ".join(args)))

    def test_rectifier(self):
        for scenario in ("box", "tube", "obstacle"):
            self.check("rectifier.launch", ["/rectifier_node"], "scenario:=" + scenario)
        self.check("rectifier.launch", ["/rectifier_node", "/rviz"], "rviz:=true")

    def test_sim(self):
        for scenario in ("box", "tube", "obstacle"):
            for pilot in ("wall_pusher", "novice", "circler", "rammer", "expert", "bang_bang"):
                self.check("sim.launch", ["/rectifier_node", "/quadrotor_sim_node", "/pilot_node"],
                           "scenario:=" + scenario, "pilot:=" + pilot)
        code, out = nodes("sim.launch", "pilot:=none")
        self.assertEqual(code, 0, out)
        self.assertNotIn("/pilot_node", out)

    def test_next_scenario_by_the_curriculum(self):
        # A pilot with no rounds yet flies the curriculum's first level; the rectifier, the
        # simulator and the pilot all load it.
        curriculum = os.path.join(PKG, "config", "curriculum.yaml")
        args = ["scenario:=next", "curriculum:=" + curriculum, "pilot_name:=nobody_yet",
                "database:=/nonexistent/lab.sqlite"]
        self.check("sim.launch", ["/rectifier_node", "/quadrotor_sim_node", "/pilot_node"], *args)
        out = subprocess.run(["roslaunch", "--dump-params", os.path.join(PKG, "launch", "sim.launch")]
                             + args, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                             timeout=60)
        self.assertEqual(out.returncode, 0, out.stderr)
        params = yaml.safe_load(out.stdout)
        for node in ("/rectifier_node", "/quadrotor_sim_node", "/pilot_node"):
            self.assertEqual(params[node + "/scenario"]["name"], "box", node)
        self.assertEqual(params["/rectifier_node/training/pilot_name"], "nobody_yet")
        # A curriculum that does not validate stops the launch.
        code, out = nodes("rectifier.launch", "scenario:=next", "curriculum:=/nonexistent.yaml")
        self.assertNotEqual(code, 0, out)

    def test_teleop_without_crazyflie_ros(self):
        self.check("teleop.launch", ["/crazyflie/rectifier_node", "/crazyflie/joystick_node"],
                   "crazyflie_driver:=false", "use_joy_package:=false")

    def test_teleop_with_crazyflie_ros(self):
        self.check("teleop.launch", ["/crazyflie_server", "/crazyflie/crazyflie_add",
                                     "/crazyflie/joy", "/crazyflie/rectifier_node"])
        # The command doc/flight_day.md gives for a vehicle switched on late.
        self.check("crazyflie_add.launch", ["/crazyflie_add"], "uri:=radio://0/80/2M")

    def test_replay(self):
        path = os.path.join(PKG, "launch", "replay.launch")
        if not os.path.exists(path):
            self.skipTest("no replay.launch yet")
        self.check("replay.launch", ["/rectifier_node"], "bag:=/tmp/none.bag")

    def test_every_node_clears_its_parameters(self):
        # Stale parameters from an earlier run on the same roscore must not fill in keys that a
        # file no longer has (bad_params.py checks the effect on rectifier_node).
        for launch in sorted(os.listdir(os.path.join(PKG, "launch"))):
            if not launch.endswith(".launch"):
                continue
            root = ElementTree.parse(os.path.join(PKG, "launch", launch)).getroot()
            for node in root.iter("node"):
                self.assertEqual(node.get("clear_params"), "true", "%s: node %s has no "
                                 "clear_params=\"true\"" % (launch, node.get("name")))

    def test_every_launch_file_is_checked(self):
        checked = {"rectifier.launch", "sim.launch", "teleop.launch", "replay.launch",
                   "crazyflie_add.launch"}
        present = set(f for f in os.listdir(os.path.join(PKG, "launch")) if f.endswith(".launch"))
        self.assertEqual(present - checked, set())


if __name__ == "__main__":
    rostest.rosrun("cbf_teleop", "launch_files", LaunchFiles)
