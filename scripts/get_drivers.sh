#!/usr/bin/env bash
# Puts crazyflie_ros and the ROS `joy` driver into a catkin workspace on Debian 12, at the commits
# of config/drivers.rosinstall, with the fixes they need there, then builds the workspace:
#   scripts/get_drivers.sh ~/catkin_ws        # sources in ~/catkin_ws/src, then catkin_make
# Fixes (each is checked and skipped when already applied, so the script can run again):
#  - joy: its CMakeLists.txt and package.xml need roslint, which Debian 12 does not package:
#    drop it (it only adds a lint test).
#  - joystick_drivers: only joy is built (ps3joy, spacenav_node, wiimote get CATKIN_IGNORE).
#  - crazyflie_demo (a build_depend of crazyflie_driver): `_1` -> `boost::placeholders::_1`
#    (Boost 1.74 no longer puts the placeholders in the global namespace).
#  - crazyflie_server: stops its vehicles on the way out (CrazyflieROS::stop(), which sends 100
#    zero-thrust setpoints), so a driver stopped by Ctrl-C or roslaunch does not leave the last
#    setpoint in the vehicle for the firmware's 2 s watchdog.
#  - Debian packages: libtf-dev (crazyflie_driver), libusb-1.0-0-dev (crazyflie_cpp).
# Environment: CBF_DRIVERS_NO_APT=1 skips apt-get, CBF_DRIVERS_NO_BUILD=1 skips catkin_make,
# CBF_DRIVERS_URL_<local-name with / and - as _> overrides a clone URL (e.g. a local mirror).
set -euo pipefail

ws="${1:?usage: get_drivers.sh CATKIN_WORKSPACE}"
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
export PATH="/usr/bin:$PATH"
mkdir -p "$ws/src"
ws="$(cd "$ws" && pwd)"

if [ "${CBF_DRIVERS_NO_APT:-0}" != 1 ]; then
  sudo=""
  [ "$(id -u)" -ne 0 ] && sudo="sudo"
  $sudo apt-get install -y -qq --no-install-recommends libtf-dev libusb-1.0-0-dev \
    libdiagnostic-updater-dev libsensor-msgs-dev libstd-msgs-dev libgeometry-msgs-dev \
    libstd-srvs-dev ros-message-generation
fi

# name url commit, one per line, from the .rosinstall.
python3 - "$here/config/drivers.rosinstall" > "$ws/src/.cbf_drivers" <<'PY'
import sys, yaml
for entry in yaml.safe_load(open(sys.argv[1])):
    g = entry["git"]
    print(g["local-name"], g["uri"], g["version"])
PY
while read -r name url commit; do
  var="CBF_DRIVERS_URL_$(echo "$name" | tr '/-' '__')"
  url="${!var:-$url}"
  dir="$ws/src/$name"
  if [ ! -d "$dir/.git" ] && [ ! -f "$dir/.git" ]; then
    rm -rf "$dir"  # an empty submodule directory
    git clone -q "$url" "$dir"
  fi
  git -C "$dir" fetch -q origin "$commit" 2>/dev/null || git -C "$dir" fetch -q origin
  git -C "$dir" checkout -q "$commit"
  echo "get_drivers: $name at $(git -C "$dir" rev-parse --short HEAD)"
done < "$ws/src/.cbf_drivers"
rm -f "$ws/src/.cbf_drivers"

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
# crazyflie_server: zero thrust on the way out.
server="$src/crazyflie_ros/crazyflie_driver/src/crazyflie_server.cpp"
if ! grep -q "cbf_teleop: stop every vehicle" "$server"; then
  python3 - "$server" <<'PY'
import sys
path = sys.argv[1]
s = open(path).read()
anchor = """    while(ros::ok()) {
      // Execute any ROS related functions now
      callback_queue.callAvailable(ros::WallDuration(0.0));
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
"""
if s.count(anchor) != 1:
    sys.exit("get_drivers: crazyflie_server.cpp changed, cannot add the zero-thrust stop")
s = s.replace(anchor, anchor + """    // cbf_teleop: stop every vehicle (100 zero-thrust setpoints each) before exiting.
    for (auto& cf : m_crazyflies) {
      cf.second->stop();
    }
""")
open(path, "w").write(s)
PY
fi
grep -q "boost::placeholders::_1" "$src/crazyflie_ros/crazyflie_demo/src/quadrotor_teleop.cpp"
! grep -q roslint "$src/joystick_drivers/joy/CMakeLists.txt"
echo "get_drivers: fixes applied"

if [ "${CBF_DRIVERS_NO_BUILD:-0}" != 1 ]; then
  (cd "$ws" && catkin_make -DPYTHON_EXECUTABLE=/usr/bin/python3 -DCMAKE_BUILD_TYPE=Release \
     -j"${CBF_JOBS:-2}")
  echo "get_drivers: built; source $ws/devel/setup.bash (after the workspace with cbf_teleop," \
       "or put cbf_teleop in $ws/src too)"
fi
