#!/usr/bin/env python3
"""rostest: scripts/get_drivers.sh on a fresh image, against stand-in repositories.

The repositories are made here (git init, a few files holding the lines the script patches), the
.rosinstall points at them (CBF_DRIVERS_ROSINSTALL), and apt-get, sudo, dpkg-query and catkin_make
are stand-ins on PATH that record what they were asked: no network, no build."""
import os
import shutil
import subprocess
import tempfile
import textwrap
import unittest

import rospkg
import rostest

SCRIPT = os.path.join(rospkg.RosPack().get_path("cbf_teleop"), "scripts", "get_drivers.sh")

# The lines of crazyflie_server.cpp that the script's patches anchor on, as the pinned commit has
# them, with a little around them.
SERVER = textwrap.dedent("""\
    #include <thread>
    #include <mutex>
    class CrazyflieROS {
      void run() {
        ROS_INFO_NAMED(m_tf_prefix, "Ready...");
        // Send 0 thrust initially for thrust-lock
        for (int i = 0; i < 100; ++i) {
           m_cf.sendSetpoint(0, 0, 0, 0);
        }

        while(!m_isEmergency) {
        }
      }
      void onEmptyAck(const crtpPlatformRSSIAck* data) {
          std_msgs::Float32 msg;
          m_pubRssi.publish(msg);
      }
      bool m_sentSetpoint, m_sentExternalPosition;
    };
    class CrazyflieServer {
      void run() {
        while(ros::ok()) {
          // Execute any ROS related functions now
          callback_queue.callAvailable(ros::WallDuration(0.0));
          std::this_thread::sleep_for(std::chrono::milliseconds(1));
        }
      }
    };
    """)

FILES = {
    "crazyflie_ros": {
        "crazyflie_driver/src/crazyflie_server.cpp": SERVER,
        "crazyflie_demo/src/quadrotor_teleop.cpp": "bind(&Teleop::cb, this, _1);\n",
        "crazyflie_tools/CMakeLists.txt": "\n",
    },
    "crazyflie_ros/crazyflie_cpp": {"CMakeLists.txt": "\n"},
    "joystick_drivers": {
        "joy/CMakeLists.txt": "find_package(catkin REQUIRED COMPONENTS roscpp roslint)\n"
                              "roslint_cpp()\nroslint_add_test()\n",
        "joy/package.xml": "<build_depend>roslint</build_depend>\n",
        "ps3joy/package.xml": "\n",
        "wiimote/package.xml": "\n",
    },
}

STANDINS = {
    # Every package missing, as on a fresh image.
    "dpkg-query": "exit 1\n",
    "apt-get": 'echo "apt-get $*" >> "$CALLS"\n',
    "sudo": '"$@"\n',
    "catkin_make": 'echo "catkin_make $*" >> "$CALLS"\n',
}


def run(*cmd, cwd=None, env=None):
    return subprocess.run(cmd, cwd=cwd, env=env, stdout=subprocess.PIPE,
                          stderr=subprocess.STDOUT, text=True, timeout=120)


class GetDrivers(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.mkdtemp(prefix="get_drivers_")
        self.ws = os.path.join(self.tmp, "ws")
        self.calls = os.path.join(self.tmp, "calls")
        bin_dir = os.path.join(self.tmp, "bin")
        os.makedirs(bin_dir)
        for name, body in STANDINS.items():
            path = os.path.join(bin_dir, name)
            with open(path, "w") as f:
                f.write("#!/bin/sh\n" + body)
            os.chmod(path, 0o755)
        entries = []
        for name, files in FILES.items():
            repo = os.path.join(self.tmp, "repos", name.replace("/", "_"))
            for rel, text in files.items():
                os.makedirs(os.path.dirname(os.path.join(repo, rel)), exist_ok=True)
                with open(os.path.join(repo, rel), "w") as f:
                    f.write(text)
            run("git", "init", "-q", repo)
            run("git", "-C", repo, "add", "-A")
            run("git", "-C", repo, "-c", "user.name=t", "-c", "user.email=t@t", "commit", "-qm",
                "pinned")
            commit = run("git", "-C", repo, "rev-parse", "HEAD").stdout.strip()
            entries.append("- git: {local-name: %s, uri: %s, version: %s}" % (name, repo, commit))
        self.rosinstall = os.path.join(self.tmp, "drivers.rosinstall")
        with open(self.rosinstall, "w") as f:
            f.write("\n".join(entries) + "\n")
        self.env = dict(os.environ, CALLS=self.calls, CBF_DRIVERS_ROSINSTALL=self.rosinstall,
                        PATH=bin_dir + ":" + os.environ["PATH"])

    def tearDown(self):
        shutil.rmtree(self.tmp)

    def get_drivers(self, *args, **env):
        return run("bash", SCRIPT, *args, env=dict(self.env, **env))

    def calls_made(self):
        if not os.path.exists(self.calls):
            return []
        with open(self.calls) as f:
            return f.read().splitlines()

    def server(self):
        path = os.path.join(self.ws, "src", "crazyflie_ros", "crazyflie_driver", "src",
                            "crazyflie_server.cpp")
        with open(path) as f:
            return f.read()

    def test_fresh_image_updates_the_package_lists_first_and_patches_once(self):
        out = self.get_drivers(self.ws)
        self.assertEqual(out.returncode, 0, out.stdout)
        calls = self.calls_made()
        apt = [c for c in calls if c.startswith("apt-get")]
        self.assertEqual(len(apt), 2, calls)
        self.assertTrue(apt[0].startswith("apt-get update"), calls)
        self.assertIn("install", apt[1])
        self.assertIn("libusb-1.0-0-dev", apt[1])
        make = [c for c in calls if c.startswith("catkin_make")]
        self.assertEqual(len(make), 1, calls)
        self.assertIn("-DPython3_EXECUTABLE=/usr/bin/python3", make[0])
        # The hand-run command is printed with what it needs.
        self.assertIn("catkin_make -DPYTHON_EXECUTABLE=/usr/bin/python3 "
                      "-DPython3_EXECUTABLE=/usr/bin/python3", out.stdout)
        first = self.server()
        # rssi only once the vehicle's set-up is done: the flag set after the 100 zero setpoints,
        # read first thing in the ack callback.
        self.assertLess(first.index("m_cf.sendSetpoint(0, 0, 0, 0)"),
                        first.index("m_cbfReady = true"))
        self.assertLess(first.index("m_cbfReady = true"), first.index("while(!m_isEmergency)"))
        ack = first.index("void onEmptyAck")
        self.assertLess(ack, first.index("if (!m_cbfReady) return;"))
        self.assertLess(first.index("if (!m_cbfReady) return;"), first.index("m_pubRssi.publish"))
        self.assertIn("cf.second->stop();", first)
        # Again: nothing patched twice.
        out = self.get_drivers(self.ws, CBF_DRIVERS_NO_APT="1")
        self.assertEqual(out.returncode, 0, out.stdout)
        self.assertEqual(self.server(), first)
        for marker in ("m_cbfReady = true", "if (!m_cbfReady) return;", "cf.second->stop();",
                       "#include <atomic>"):
            self.assertEqual(first.count(marker), 1, marker)

    def test_a_directory_that_is_not_a_checkout_is_never_deleted(self):
        mine = os.path.join(self.ws, "src", "joystick_drivers")
        os.makedirs(mine)
        with open(os.path.join(mine, "my_changes.cpp"), "w") as f:
            f.write("// a week of work\n")
        out = self.get_drivers(self.ws, CBF_DRIVERS_NO_APT="1", CBF_DRIVERS_NO_BUILD="1")
        self.assertNotEqual(out.returncode, 0)
        self.assertIn(mine + " exists and is not a git checkout", out.stdout)
        self.assertTrue(os.path.exists(os.path.join(mine, "my_changes.cpp")))

    def test_help_documents_the_overrides(self):
        out = self.get_drivers("--help")
        self.assertEqual(out.returncode, 0)
        for name in ("CBF_DRIVERS_URL_crazyflie_ros", "CBF_DRIVERS_URL_crazyflie_ros_crazyflie_cpp",
                     "CBF_DRIVERS_URL_joystick_drivers", "CBF_DRIVERS_ROSINSTALL",
                     "CBF_DRIVERS_NO_APT", "CBF_DRIVERS_NO_BUILD"):
            self.assertIn(name, out.stdout)
        self.assertNotEqual(self.get_drivers().returncode, 0)  # no workspace: usage, non-zero

    def test_an_url_override_is_cloned_from(self):
        fork = os.path.join(self.tmp, "fork")
        run("git", "clone", "-q", os.path.join(self.tmp, "repos", "joystick_drivers"), fork)
        out = self.get_drivers(self.ws, CBF_DRIVERS_NO_APT="1", CBF_DRIVERS_NO_BUILD="1",
                               CBF_DRIVERS_URL_joystick_drivers=fork)
        self.assertEqual(out.returncode, 0, out.stdout)
        origin = run("git", "-C", os.path.join(self.ws, "src", "joystick_drivers"), "remote",
                     "get-url", "origin").stdout.strip()
        self.assertEqual(origin, fork)


if __name__ == "__main__":
    rostest.rosrun("cbf_teleop", "get_drivers_script", GetDrivers)
