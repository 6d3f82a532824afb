#!/usr/bin/env bash
# Builds cbf_teleop and runs every test: the ROS-free core alone (plain CMake, no ROS), then all
# gtests and rostests of the catkin package, then the sanitizer stage
# (scripts/ci/test_sanitized.sh: ASan + UBSan gtests, rostests against the sanitized nodes, the
# deterministic fuzzing stage). Exits non-zero if anything fails.
#   CBF_WS=<dir>        catkin workspace to use (default: $TMPDIR/cbf_teleop_ws)
#   CBF_SANITIZE=0      skip the sanitizer stage (its own options: scripts/ci/test_sanitized.sh)
#   CBF_LONG=1          the long mode, after everything else: the soak in the core for 24
#                       simulated hours and rectifier_node under sim.launch for an hour
#                       (doc/testing.md)
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/common.sh"

cbf_install_deps

echo "== the libraries: no ROS include in the ROS-free ones, each only on the ones below it; plain CMake"
ros_free=()
for lib in core analysis sim training; do
  ros_free+=("$CBF_SRC/include/cbf_teleop/$lib" "$CBF_SRC/src/$lib")
done
if grep -rnE '#include *[<"](ros/|[a-z_]+_msgs/|tf2_ros/|rosbag/|xmlrpcpp/|cbf_teleop/wrapper/)' \
     "${ros_free[@]}"; then
  echo "the ROS-free libraries include ROS or wrapper headers (above)" >&2
  exit 1
fi
# The flight code (core) never includes the analysis or the harness; the analysis never the
# harness (sim) nor the training log; the training log never the harness.
if grep -rnE '#include *"cbf_teleop/(analysis|sim|training)/' "$CBF_SRC/include/cbf_teleop/core" \
     "$CBF_SRC/src/core" ||
   grep -rnE '#include *"cbf_teleop/(sim|training)/' "$CBF_SRC/include/cbf_teleop/analysis" \
     "$CBF_SRC/src/analysis" ||
   grep -rnE '#include *"cbf_teleop/sim/' "$CBF_SRC/include/cbf_teleop/training" \
     "$CBF_SRC/src/training"; then
  echo "a library includes one that depends on it (above): core <- analysis <- sim, training" >&2
  exit 1
fi
# The same for the ROS wrapper: the flight nodes' library (wrapper/flight) never includes the
# harness or the other wrapper libraries; the replay's never the harness.
if grep -rnE '#include *"cbf_teleop/(sim|wrapper/sim|wrapper/replay)/' \
     "$CBF_SRC/include/cbf_teleop/wrapper/flight" "$CBF_SRC/src/wrapper/flight" ||
   grep -rnE '#include *"cbf_teleop/(sim|wrapper/sim)/' "$CBF_SRC/include/cbf_teleop/wrapper/replay" \
     "$CBF_SRC/src/wrapper/replay"; then
  echo "a wrapper library includes the harness or one that depends on it (above):" \
    "wrapper/flight <- wrapper/sim, wrapper/replay" >&2
  exit 1
fi
cmake -S "$CBF_SRC" -B "$CBF_WS/core_only" -DCBF_TELEOP_CORE_ONLY=ON -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$CBF_WS/core_only" -j"$CBF_JOBS" --target cbf_teleop_core cbf_teleop_analysis \
  cbf_teleop_sim cbf_teleop_training

echo "== catkin package: build, gtests, rostests"
cbf_build
# What the flight nodes load of this package, and the libraries those need in turn: the flight
# wrapper, the flight code and the training log (ROS-free, on the analysis), and nothing else:
# never the harness (cbf_teleop_sim) nor the sim or replay wrappers. A new library here is a
# decision: add it to the list.
flight_libraries='^libcbf_teleop_(wrapper_flight|core|analysis|training)\.so$'
for exe in rectifier_node joystick_node; do
  loaded="$(ldd "$CBF_WS/devel/lib/cbf_teleop/$exe" | awk '$1 ~ /^libcbf_teleop_/ {print $1}')"
  if ! grep -qx 'libcbf_teleop_wrapper_flight\.so' <<<"$loaded" ||
     grep -vE "$flight_libraries" <<<"$loaded"; then
    echo "$exe must load libcbf_teleop_wrapper_flight and no library of this package outside" \
      "$flight_libraries (above: those it loads that are not)" >&2
    exit 1
  fi
done
rm -rf "$CBF_WS/build/test_results"
cbf_source
set +e
(cd "$CBF_WS" && catkin_make -DPYTHON_EXECUTABLE=/usr/bin/python3 run_tests -j1)
catkin_test_results "$CBF_WS/build/test_results" > "$CBF_WS/test_summary.txt" 2>&1
results_status=$?
/usr/bin/python3 "$CBF_SRC/scripts/ci/summarize_test_results.py" "$CBF_WS/build/test_results"
summary_status=$?
set -e

# A second build with ASan + UBSan: every gtest again, then each fuzzer for a bounded time.
sanitized_status=0
if [ "${CBF_SANITIZE:-1}" != 0 ]; then
  CBF_WS="$CBF_WS" "$CBF_SRC/scripts/ci/test_sanitized.sh" || sanitized_status=$?
fi
# The long mode: a simulated day in the core's lock-step loop, and an hour of real time under
# sim.launch with the node's memory and CPU sampled.
long_status=0
if [ "${CBF_LONG:-0}" != 0 ]; then
  echo "== long mode: the soak in the core, 24 simulated hours"
  CBF_TELEOP_SOAK_HOURS=24 CBF_TELEOP_LONG=1 "$CBF_WS/devel/lib/cbf_teleop/test_soak" ||
    long_status=1
  echo "== long mode: rectifier_node under sim.launch for an hour (soak_sim.test)"
  ROS_HOME="$CBF_WS/ros_home_long" rostest cbf_teleop soak_sim.test duration_s:=3600 ||
    long_status=1
fi
[ $results_status -eq 0 ] && [ $summary_status -eq 0 ] && [ $sanitized_status -eq 0 ] &&
  [ $long_status -eq 0 ]
