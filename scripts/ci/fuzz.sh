#!/usr/bin/env bash
# Runs every libFuzzer target of test/fuzz for a bounded time, each on its committed corpus
# (test/fuzz/corpus/<name>/: regression inputs and seeds, replayed first) plus its seeds (the
# config corpus and the package's config files for fuzz_config). New inputs go to a scratch
# directory, never into the checkout. Exits non-zero on the first crash, leak, hang or
# sanitizer report; the input that did it is in $CBF_FUZZ_OUT/<name>/crash-* (or leak-,
# timeout-, oom-); copy it to test/fuzz/corpus/<name>/ with the fix.
#   ./scripts/ci/fuzz.sh BIN_DIR [SECONDS_PER_FUZZER]     (default 20)
#   CBF_FUZZ_OUT=<dir>  where artifacts and new inputs go (default: a new temporary directory)
#   CBF_FUZZ_JOBS=N     parallel fuzzing processes per target (default 1)
#   CBF_FUZZ_SKIP="a b" fuzzers not to run (test_sanitized.sh: the ones with an open finding)
set -euo pipefail
CBF_SRC="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
bin_dir="$(cd "${1:?usage: fuzz.sh BIN_DIR [SECONDS]}" && pwd)"
seconds="${2:-20}"
out="${CBF_FUZZ_OUT:-$(mktemp -d "${TMPDIR:-/tmp}/cbf_teleop_fuzz.XXXXXX")}"
jobs="${CBF_FUZZ_JOBS:-1}"
# Abort on the first UBSan report too (the build also sets -fno-sanitize-recover).
export UBSAN_OPTIONS="${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}"
export ASAN_OPTIONS="${ASAN_OPTIONS:-detect_leaks=1}"

# libFuzzer writes fuzz-<n>.log into the current directory with -jobs: not into the checkout.
mkdir -p "$out"
out="$(cd "$out" && pwd)"
cd "$out"
status=0
for src in "$CBF_SRC"/test/fuzz/fuzz_*.cpp; do
  name="$(basename "$src" .cpp)"
  if [[ " ${CBF_FUZZ_SKIP:-} " == *" $name "* ]]; then
    echo "== $name: skipped (CBF_FUZZ_SKIP)"
    continue
  fi
  bin="$bin_dir/$name"
  if [ ! -x "$bin" ]; then
    echo "== $name: not built in $bin_dir" >&2
    status=1
    continue
  fi
  mkdir -p "$out/$name/new" "$CBF_SRC/test/fuzz/corpus/$name"
  seeds=("$CBF_SRC/test/fuzz/corpus/$name")
  if [ "$name" = fuzz_config ]; then
    seeds+=("$CBF_SRC/test/config_corpus" "$CBF_SRC/config" "$CBF_SRC/config/scenarios"
            "$CBF_SRC/config/joystick")
  fi
  echo "== $name: ${seconds}s"
  set +e
  "$bin" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -max_len=8192 \
    -print_final_stats=1 -jobs="$jobs" -workers="$jobs" \
    -artifact_prefix="$out/$name/" "$out/$name/new" "${seeds[@]}" \
    > "$out/$name/log.txt" 2>&1
  code=$?
  set -e
  grep -E "^stat::number_of_executed_units|^stat::new_units_added|^#[0-9]+.*DONE" \
    "$out/$name/log.txt" | tail -3 || true
  if [ $code -ne 0 ]; then
    echo "$name FAILED (exit $code): see $out/$name/log.txt" >&2
    grep -E "ERROR|SUMMARY|fuzz_[a-z_]+: |runtime error" "$out/$name/log.txt" | head -5 >&2 || true
    ls "$out/$name"/crash-* "$out/$name"/leak-* "$out/$name"/timeout-* "$out/$name"/oom-* \
      2>/dev/null >&2 || true
    status=1
  fi
done
exit $status
