#!/usr/bin/env bash
# The sanitizer stage of the tests: builds cbf_teleop with clang, AddressSanitizer and UBSan
# (-DCBF_TELEOP_SANITIZE=ON) and the libFuzzer targets (-DCBF_TELEOP_FUZZ=ON) in a second
# workspace, runs every gtest there (a memory error, a leak or undefined behaviour fails the
# test), then each fuzzer for a bounded time (scripts/fuzz.sh). Called by scripts/test.sh.
#   CBF_WS=<dir>           the normal workspace; this one is $CBF_WS/sanitized
#   CBF_FUZZ_SECONDS=N     seconds per fuzzer (default 20; 0: build the fuzzers, do not run them)
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/common.sh"

CBF_APT_PACKAGES+=(clang libclang-rt-14-dev)
cbf_install_deps
san_ws="$CBF_WS/sanitized"
export ASAN_OPTIONS="detect_leaks=1:strict_string_checks=1:detect_stack_use_after_return=1"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"

echo "== sanitizers: build with clang, ASan + UBSan, and the fuzzers ($san_ws)"
CBF_WS="$san_ws" cbf_build -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ \
  -DCBF_TELEOP_SANITIZE=ON -DCBF_TELEOP_FUZZ=ON

echo "== sanitizers: gtests"
rm -rf "$san_ws/build/test_results"
set +e
(cd "$san_ws" && catkin_make -DPYTHON_EXECUTABLE=/usr/bin/python3 run_tests_cbf_teleop_gtest -j1)
/usr/bin/python3 "$CBF_SRC/scripts/summarize_test_results.py" "$san_ws/build/test_results"
gtest_status=$?
set -e

fuzz_status=0
if [ "${CBF_FUZZ_SECONDS:-20}" != 0 ]; then
  echo "== fuzzers: ${CBF_FUZZ_SECONDS:-20} s each"
  "$CBF_SRC/scripts/fuzz.sh" "$san_ws/devel/lib/cbf_teleop" "${CBF_FUZZ_SECONDS:-20}" ||
    fuzz_status=$?
fi
[ $gtest_status -eq 0 ] && [ $fuzz_status -eq 0 ]
