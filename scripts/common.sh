#!/usr/bin/env bash
# Shared by scripts/demo.sh and scripts/test.sh: install what is missing, build the package in a
# catkin workspace outside the checkout, and source it.
set -euo pipefail

CBF_SRC="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
CBF_WS="${CBF_WS:-${TMPDIR:-/tmp}/cbf_teleop_ws}"
CBF_JOBS="${CBF_JOBS:-2}"
# Debian's python3 is the one with the ROS modules; the PATH may have another one first.
export PATH="/usr/bin:$PATH"
# shellcheck source=apt_install.sh
source "$CBF_SRC/scripts/apt_install.sh"

# Debian 12 packages the build, the tests and the tools need (ROS 1 comes from Debian itself).
CBF_APT_PACKAGES=(
  build-essential cmake catkin python3-catkin-pkg ros-core-dev libroscpp-dev librosbag-dev
  libroslz4-dev libbz2-dev
  librostest-dev python3-rostest python3-rosbag python3-roslaunch
  libtf2-ros-dev libtopic-tools-dev libsensor-msgs-dev libgeometry-msgs-dev libnav-msgs-dev libros-rosgraph-msgs-dev
  libvisualization-msgs-dev libdiagnostic-msgs-dev libdiagnostic-updater-dev libstd-srvs-dev
  ros-message-generation libeigen3-dev libgtest-dev libbenchmark-dev
  libyaml-cpp-dev libsqlite3-dev python3-yaml python3-matplotlib python3-numpy python3-pytest
  python3-std-msgs python3-geometry-msgs python3-sensor-msgs python3-nav-msgs
  python3-visualization-msgs python3-diagnostic-msgs python3-std-srvs
)

cbf_install_deps() { cbf_apt_install "${CBF_APT_PACKAGES[@]}"; }

cbf_build() {
  mkdir -p "$CBF_WS/src"
  ln -sfn "$CBF_SRC" "$CBF_WS/src/cbf_teleop"
  (cd "$CBF_WS" && catkin_make -DPYTHON_EXECUTABLE=/usr/bin/python3 \
     -DPython3_EXECUTABLE=/usr/bin/python3 -DCMAKE_BUILD_TYPE=Release -j"$CBF_JOBS" "$@")
}

cbf_source() {
  set +u
  # shellcheck disable=SC1091
  source "$CBF_WS/devel/setup.bash"
  set -u
  export PYTHONPATH="${PYTHONPATH:-}"
}
