#!/usr/bin/env bash
# Puts crazyflie_ros and the ROS `joy` driver into a catkin workspace on Debian 12, at the commits
# of config/drivers.rosinstall, with the fixes they need there, then builds the workspace.
# Usage and environment: scripts/get_drivers.sh --help (the same text is in doc/flight_day.md).
# Fixes (each is checked and skipped when already applied, so the script can run again):
#  - joy: its CMakeLists.txt and package.xml need roslint, which Debian 12 does not package:
#    drop it (it only adds a lint test).
#  - joystick_drivers: only joy is built (ps3joy, spacenav_node, wiimote get CATKIN_IGNORE).
#  - crazyflie_demo (a build_depend of crazyflie_driver): `_1` -> `boost::placeholders::_1`
#    (Boost 1.74 no longer puts the placeholders in the global namespace).
#  - crazyflie_server: stops its vehicles on the way out (CrazyflieROS::stop(), which sends 100
#    zero-thrust setpoints), so a driver stopped by Ctrl-C or roslaunch does not leave the last
#    setpoint in the vehicle for the firmware's 2 s watchdog.
#  - crazyflie_server: publishes rssi only once the vehicle's connection set-up is done ("Ready",
#    when it starts forwarding cmd_vel), so rectifier_node's link_topic means "the driver
#    forwards commands" (it also asks update_params, which the server answers only then).
#  - Debian packages: libtf-dev (crazyflie_driver), libusb-1.0-0-dev (crazyflie_cpp).
set -euo pipefail

usage() {
  cat <<'EOF'
usage: scripts/get_drivers.sh CATKIN_WORKSPACE
  Clones crazyflie_ros (with crazyflie_cpp) and joystick_drivers into CATKIN_WORKSPACE/src at
  the commits of config/drivers.rosinstall, applies the fixes Debian 12 needs, installs the
  Debian packages they build against (apt-get update first, only if one is missing; as root or
  through sudo) and builds the workspace with catkin_make. Safe to run again. A directory at a
  checkout path that is not a git checkout is left alone: the script stops and names it.
environment:
  CBF_DRIVERS_URL_crazyflie_ros              clone URL instead of the .rosinstall's (a mirror,
  CBF_DRIVERS_URL_crazyflie_ros_crazyflie_cpp  a fork, a local path); the name is the
  CBF_DRIVERS_URL_joystick_drivers           local-name with / and - as _
  CBF_DRIVERS_ROSINSTALL=FILE                another .rosinstall (other commits)
  CBF_DRIVERS_NO_APT=1                       skip apt-get
  CBF_DRIVERS_NO_BUILD=1                     skip catkin_make
  CBF_JOBS=N                                 parallel build jobs (default 2)
EOF
}

case "${1:-}" in
  -h | --help)
    usage
    exit 0
    ;;
  "")
    usage >&2
    exit 2
    ;;
esac
ws="$1"
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
# shellcheck source=apt_install.sh
source "$here/scripts/apt_install.sh"
# Debian's python3 has the ROS modules; the PATH may have another one first (pyenv, conda).
python=/usr/bin/python3
rosinstall="${CBF_DRIVERS_ROSINSTALL:-$here/config/drivers.rosinstall}"
mkdir -p "$ws/src"
ws="$(cd "$ws" && pwd)"

if [ "${CBF_DRIVERS_NO_APT:-0}" != 1 ]; then
  cbf_apt_install libtf-dev libusb-1.0-0-dev libdiagnostic-updater-dev libsensor-msgs-dev \
    libstd-msgs-dev libgeometry-msgs-dev libstd-srvs-dev ros-message-generation
fi

# name url commit, one per line, from the .rosinstall.
list="$("$python" - "$rosinstall" <<'PY'
import sys, yaml
for entry in yaml.safe_load(open(sys.argv[1])):
    g = entry["git"]
    print(g["local-name"], g["uri"], g["version"])
PY
)"
while read -r name url commit; do
  var="CBF_DRIVERS_URL_$(echo "$name" | tr '/-' '__')"
  url="${!var:-$url}"
  dir="$ws/src/$name"
  if [ ! -d "$dir/.git" ] && [ ! -f "$dir/.git" ]; then
    # An empty directory is a submodule placeholder (crazyflie_ros/crazyflie_cpp): clone into it.
    # Anything else there is somebody's work: never delete it.
    if [ -e "$dir" ] && ! rmdir "$dir" 2>/dev/null; then
      echo "get_drivers: $dir exists and is not a git checkout; move it away (or delete it)" \
           "and run again" >&2
      exit 1
    fi
    git clone -q "$url" "$dir"
  fi
  git -C "$dir" fetch -q origin "$commit" 2>/dev/null || git -C "$dir" fetch -q origin
  git -C "$dir" checkout -q "$commit"
  echo "get_drivers: $name at $(git -C "$dir" rev-parse --short HEAD)"
done <<< "$list"

src="$ws/src"
# joy without roslint.
sed -i -e 's/ roslint)/)/' -e '/^ *roslint_cpp()/d' -e '/^ *roslint_add_test()/d' \
  "$src/joystick_drivers/joy/CMakeLists.txt"
sed -i '/<build_depend>roslint<\/build_depend>/d' "$src/joystick_drivers/joy/package.xml"
for p in ps3joy spacenav_node wiimote joystick_drivers; do
  [ -d "$src/joystick_drivers/$p" ] && touch "$src/joystick_drivers/$p/CATKIN_IGNORE"
done
# crazyflie_tools (a submodule of plain CMake tools) is not needed.
[ -d "$src/crazyflie_ros/crazyflie_tools" ] && touch "$src/crazyflie_ros/crazyflie_tools/CATKIN_IGNORE"
# crazyflie_demo with Boost >= 1.73.
sed -i 's/\([(, ]\)_1)/\1boost::placeholders::_1)/' "$src/crazyflie_ros/crazyflie_demo/src/quadrotor_teleop.cpp"
# crazyflie_server: zero thrust on the way out; rssi only once ready.
"$python" - "$src/crazyflie_ros/crazyflie_driver/src/crazyflie_server.cpp" <<'PY'
import sys
path = sys.argv[1]
s = open(path).read()


def patch(marker, anchor, addition, what, before=False):
    """Inserts `addition` after (or before) `anchor`, unless `marker` shows it is there."""
    global s
    if marker in s:
        return
    if s.count(anchor) != 1:
        sys.exit("get_drivers: crazyflie_server.cpp changed, cannot add " + what)
    s = s.replace(anchor, addition + anchor if before else anchor + addition)


patch("cbf_teleop: stop every vehicle", """    while(ros::ok()) {
      // Execute any ROS related functions now
      callback_queue.callAvailable(ros::WallDuration(0.0));
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
""", """    // cbf_teleop: stop every vehicle (100 zero-thrust setpoints each) before exiting.
    for (auto& cf : m_crazyflies) {
      cf.second->stop();
    }
""", "the zero-thrust stop")
patch("#include <atomic>", "#include <thread>\n", "#include <atomic>\n", "<atomic>", before=True)
patch("m_cbfReady{false}", """  bool m_sentSetpoint, m_sentExternalPosition;
""", """  // cbf_teleop: the connection set-up is done; rssi is published from then on only.
  std::atomic<bool> m_cbfReady{false};
""", "the ready flag")
patch("m_cbfReady = true", """    // Send 0 thrust initially for thrust-lock
    for (int i = 0; i < 100; ++i) {
       m_cf.sendSetpoint(0, 0, 0, 0);
    }
""", """    m_cbfReady = true;  // cbf_teleop: cmd_vel is forwarded from here on
""", "the ready point")
patch("if (!m_cbfReady) return;", """  void onEmptyAck(const crtpPlatformRSSIAck* data) {
""", """      if (!m_cbfReady) return;  // cbf_teleop: no link before the set-up is done
""", "the rssi gate")
open(path, "w").write(s)
PY
grep -q "boost::placeholders::_1" "$src/crazyflie_ros/crazyflie_demo/src/quadrotor_teleop.cpp"
! grep -q roslint "$src/joystick_drivers/joy/CMakeLists.txt"
echo "get_drivers: fixes applied"

# The python3 that has the ROS modules: catkin asks for it under both names, and another one
# first on PATH (a conda or pyenv python3) is taken otherwise.
build=(catkin_make "-DPYTHON_EXECUTABLE=$python" "-DPython3_EXECUTABLE=$python"
       -DCMAKE_BUILD_TYPE=Release)
if [ "${CBF_DRIVERS_NO_BUILD:-0}" != 1 ]; then
  (cd "$ws" && "${build[@]}" -j"${CBF_JOBS:-2}")
  echo "get_drivers: built; source $ws/devel/setup.bash (after the workspace with cbf_teleop," \
       "or put cbf_teleop in $ws/src too)"
fi
echo "get_drivers: to build $ws again by hand: cd $ws && ${build[*]}"
