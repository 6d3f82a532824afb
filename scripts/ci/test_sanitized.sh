#!/usr/bin/env bash
# The sanitizer stage of the tests: builds cbf_teleop with clang, AddressSanitizer and UBSan
# (-DCBF_TELEOP_SANITIZE=ON) and the libFuzzer targets (-DCBF_TELEOP_FUZZ=ON) in a second
# workspace, runs every gtest there (a memory error, a leak or undefined behaviour fails the
# test), then a chosen set of rostests against the sanitized nodes, then the fuzzers'
# deterministic gating stage (scripts/ci/fuzz.sh: every committed input, then a fixed seed for a
# fixed number of executions). Called by scripts/test.sh.
#   CBF_WS=<dir>                 the normal workspace; this one is $CBF_WS/sanitized
#   CBF_SANITIZED_ROSTESTS="a b" the rostests (test/ros/<name>.test) to run there ('' for none)
#   CBF_FUZZ=0                   build the fuzzers, do not run them
#   CBF_FUZZ_EXPLORE_SECONDS=N   afterwards, explore with fresh seeds for N s per fuzzer (opt-in;
#                                findings are kept and printed, see scripts/ci/fuzz.sh)
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/../common.sh"

CBF_APT_PACKAGES+=(clang libclang-rt-14-dev)
cbf_install_deps
san_ws="$CBF_WS/sanitized"
export ASAN_OPTIONS="detect_leaks=1:strict_string_checks=1:detect_stack_use_after_return=1"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"

echo "== sanitizers: build with clang, ASan + UBSan, and the fuzzers ($san_ws)"
CBF_WS="$san_ws" cbf_build -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ \
  -DCBF_TELEOP_SANITIZE=ON -DCBF_TELEOP_FUZZ=ON

# The two sweeps that exist for statistics, not for code paths, run in the normal stage only:
# the QP against its O(n^3) reference on 100,000 random problems, and 150 closed-loop flights.
# Under ASan they alone would take most of CI's time; the solver and the closed loop still run
# here under the other tests of the same binaries, and the solver under fuzz_qp.
export GTEST_FILTER="${CBF_SANITIZED_GTEST_FILTER:--QpRandom.*:*ClosedLoopSim.EveryPilot*}"
echo "== sanitizers: gtests (filter $GTEST_FILTER)"
(cd "$san_ws" && catkin_make -DPYTHON_EXECUTABLE=/usr/bin/python3 tests -j"$CBF_JOBS")
results="$san_ws/sanitized_gtests"
rm -rf "$results"
mkdir -p "$results"
export results
set +e
# A sanitizer report aborts the binary (no XML): its exit code is what counts.
find "$san_ws/devel/lib/cbf_teleop" -maxdepth 1 -name 'test_*' -type f -perm -u+x | sort |
  xargs -P "$CBF_JOBS" -I{} bash -c 'name=$(basename "$1")
    start=$(date +%s)
    if "$1" --gtest_output="xml:$results/$name.xml" > "$results/$name.log" 2>&1; then
      echo "$name: ok ($(( $(date +%s) - start )) s)"
    else
      echo "$name: FAILED ($(( $(date +%s) - start )) s), the end of $results/$name.log:"
      grep -E "ERROR: |SUMMARY: |runtime error|FAILED|Failure" "$results/$name.log" | head -20
      exit 1
    fi' _ {}
gtest_status=$?
set -e

# The rostests whose nodes meet faults, against the sanitized rectifier_node (and, in
# replay_from_sim, the sanitized simulator, pilot and rectifier_replay): the fault suites, the
# flight-day stand-ins, the node's behaviour and bad parameter files. roslaunch only logs a
# node's exit code, so each sanitizer report is written to $reports (log_path) and any report
# fails the stage, as does a failed test. Leaks the ROS client libraries keep until exit (not
# this package's code) are suppressed by test/sanitizers/lsan.supp.
default_rostests="fault_mocap fault_gamepad fault_restart fault_sim_time flight_day_late_link
  flight_day_joy_zero_axes flight_day_shutdown_zero flight_day_rosnode_kill_zero
  flight_day_missing_driver flight_day_late_emergency rectifier_node_behaviour bad_params
  replay_from_sim"
# shellcheck disable=SC2206  # a list of names, split on white space
sanitized_rostests=(${CBF_SANITIZED_ROSTESTS-$default_rostests})
rostest_status=0
if [ ${#sanitized_rostests[@]} -gt 0 ]; then
  echo "== sanitizers: rostests (${sanitized_rostests[*]})"
  reports="$san_ws/sanitizer_reports"
  logs="$san_ws/sanitized_rostests"
  rm -rf "$reports" "$logs"
  mkdir -p "$reports" "$logs"
  (
    CBF_WS="$san_ws" cbf_source
    export ROS_HOME="$san_ws/ros_home"
    export ASAN_OPTIONS="$ASAN_OPTIONS:log_path=$reports/asan"
    export UBSAN_OPTIONS="$UBSAN_OPTIONS:log_path=$reports/ubsan"
    export LSAN_OPTIONS="suppressions=$CBF_SRC/test/sanitizers/lsan.supp:print_suppressions=0"
    status=0
    for name in "${sanitized_rostests[@]}"; do
      start=$(date +%s)
      if rostest cbf_teleop "$name.test" > "$logs/$name.log" 2>&1; then
        echo "$name: ok ($(( $(date +%s) - start )) s)"
      else
        echo "$name: FAILED ($(( $(date +%s) - start )) s), the end of $logs/$name.log:"
        grep -E "FAILURE|Error|error:|FAIL" "$logs/$name.log" | head -10
        status=1
      fi
    done
    exit $status
  ) || rostest_status=1
  shopt -s nullglob
  found=("$reports"/*)
  shopt -u nullglob
  if [ ${#found[@]} -gt 0 ]; then
    echo "sanitizer reports from the rostests' nodes (${#found[@]}), the first lines of each:"
    for f in "${found[@]}"; do
      echo "-- $f"
      grep -E "ERROR: |SUMMARY: |runtime error|#[0-9] " "$f" | head -12
    done
    rostest_status=1
  fi
fi

fuzz_status=0
if [ "${CBF_FUZZ:-1}" != 0 ]; then
  echo "== fuzzers: the deterministic gating stage"
  "$CBF_SRC/scripts/ci/fuzz.sh" "$san_ws/devel/lib/cbf_teleop" || fuzz_status=$?
  if [ "${CBF_FUZZ_EXPLORE_SECONDS:-0}" != 0 ]; then
    echo "== fuzzers: exploring with fresh seeds, ${CBF_FUZZ_EXPLORE_SECONDS} s each"
    "$CBF_SRC/scripts/ci/fuzz.sh" --explore "$san_ws/devel/lib/cbf_teleop" \
      "$CBF_FUZZ_EXPLORE_SECONDS" || fuzz_status=$?
  fi
fi
[ $gtest_status -eq 0 ] && [ $rostest_status -eq 0 ] && [ $fuzz_status -eq 0 ]
