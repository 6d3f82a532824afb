#!/usr/bin/env bash
# Runs the libFuzzer targets of test/fuzz, in one of two modes.
#
#   ./scripts/ci/fuzz.sh BIN_DIR              the gating mode (CI's): deterministic
#   ./scripts/ci/fuzz.sh --explore BIN_DIR [S] exploratory: S seconds per fuzzer (default 600)
#
# Gating: each fuzzer first replays its committed corpus (test/fuzz/corpus/<name>/: regression
# inputs and seeds) and every finding an earlier exploratory run saved on this machine, then fuzzes
# from a fixed seed for a fixed number of executions (CBF_FUZZ_RUNS, or the per-fuzzer default
# below), with the address layout fixed. The same tree gives the same inputs on a machine of the
# same kind, whatever its speed or load, so a change that does not touch what a fuzzer reaches
# cannot fail this stage by a lucky draw.
#
# Exploratory: a fresh seed per fuzzer (printed), bounded by time, never run by default. Every
# finding is kept in $CBF_FUZZ_FINDINGS/<name>/ (outside the checkout; every later run of either
# mode replays it first, so it keeps failing until it is fixed and moved into the committed
# corpus) and printed in base64, so a CI log alone is enough to recover it.
#
# New inputs go to a scratch directory, never into the checkout. Exits non-zero on any crash,
# leak, timeout, out-of-memory or sanitizer report; the input that did it is printed in base64
# and kept in $CBF_FUZZ_FINDINGS/<name>/. With its fix, copy it to test/fuzz/corpus/<name>/
# under a name that says what it found.
#   CBF_FUZZ_OUT=<dir>       scratch directory (default: a new temporary directory)
#   CBF_FUZZ_FINDINGS=<dir>  kept findings (default: ${XDG_CACHE_HOME:-~/.cache}/cbf_teleop/fuzz_findings)
#   CBF_FUZZ_RUNS=N          executions per fuzzer in the gating mode (default: per fuzzer, below)
#   CBF_FUZZ_SEED=N          the gating mode's seed (default 1)
#   CBF_FUZZ_JOBS=N          exploratory mode: parallel fuzzing processes per target (default 1)
#   CBF_FUZZ_SKIP="a b"      fuzzers not to fuzz (their committed inputs are still replayed)
set -euo pipefail
CBF_SRC="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
explore=0
if [ "${1:-}" = --explore ]; then
  explore=1
  shift
fi
bin_dir="$(cd "${1:?usage: fuzz.sh [--explore] BIN_DIR [SECONDS]}" && pwd)"
seconds="${2:-600}"
out="${CBF_FUZZ_OUT:-$(mktemp -d "${TMPDIR:-/tmp}/cbf_teleop_fuzz.XXXXXX")}"
findings="${CBF_FUZZ_FINDINGS:-${XDG_CACHE_HOME:-$HOME/.cache}/cbf_teleop/fuzz_findings}"
jobs="${CBF_FUZZ_JOBS:-1}"
seed="${CBF_FUZZ_SEED:-1}"
# Abort on the first UBSan report too (the build also sets -fno-sanitize-recover).
export UBSAN_OPTIONS="${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}"
export ASAN_OPTIONS="${ASAN_OPTIONS:-detect_leaks=1}"

# Executions per fuzzer in the gating mode: about 20 s each under ASan on one core.
gating_runs() {
  case "$1" in
    fuzz_qp) echo 400000 ;;
    fuzz_joystick_map) echo 400000 ;;
    fuzz_js_event) echo 300000 ;;
    fuzz_config) echo 8000 ;;
    fuzz_bag) echo 1500 ;;
    *) echo 20000 ;;
  esac
}

# Prints an input in base64 (a CI log keeps it) and keeps a copy among the findings.
report_input() {
  local name="$1" file="$2"
  mkdir -p "$findings/$name"
  cp "$file" "$findings/$name/"
  echo "$name: $(basename "$file") ($(stat -c %s "$file") bytes), kept in $findings/$name/; base64:" >&2
  base64 -w 0 "$file" >&2
  echo >&2
}

# The gating mode runs each fuzzer with the address layout fixed (see below), where the machine
# allows it.
no_aslr=()
if [ $explore = 0 ]; then
  if setarch "$(uname -m)" -R true 2>/dev/null; then
    no_aslr=(setarch "$(uname -m)" -R)
  else
    echo "fuzz.sh: cannot turn address randomisation off here (setarch -R): the gating runs" \
      "may differ from run to run" >&2
  fi
fi

# libFuzzer writes fuzz-<n>.log into the current directory with -jobs: not into the checkout.
mkdir -p "$out"
out="$(cd "$out" && pwd)"
cd "$out"
status=0
for src in "$CBF_SRC"/test/fuzz/fuzz_*.cpp; do
  name="$(basename "$src" .cpp)"
  bin="$bin_dir/$name"
  if [ ! -x "$bin" ]; then
    echo "== $name: not built in $bin_dir" >&2
    status=1
    continue
  fi
  mkdir -p "$out/$name/new"
  shopt -s nullglob
  replay=("$CBF_SRC/test/fuzz/corpus/$name"/*)
  kept=("$findings/$name"/*)
  shopt -u nullglob
  if [ ${#kept[@]} -gt 0 ]; then
    echo "== $name: also replaying the ${#kept[@]} findings kept in $findings/$name"
    replay+=("${kept[@]}")
  fi
  echo "== $name: replaying ${#replay[@]} inputs"
  if [ ${#replay[@]} -gt 0 ] &&
     ! "$bin" -timeout=60 -rss_limit_mb=2048 "${replay[@]}" > "$out/$name/replay.txt" 2>&1; then
    echo "$name FAILED on a committed or kept input: see $out/$name/replay.txt" >&2
    grep -E "ERROR|SUMMARY|fuzz_[a-z_]+: |runtime error|^Running: " "$out/$name/replay.txt" |
      tail -6 >&2 || true
    status=1
    continue
  fi
  if [[ " ${CBF_FUZZ_SKIP:-} " == *" $name "* ]]; then
    echo "== $name: not fuzzed (CBF_FUZZ_SKIP)"
    continue
  fi
  seeds=()
  [ -d "$CBF_SRC/test/fuzz/corpus/$name" ] && seeds+=("$CBF_SRC/test/fuzz/corpus/$name")
  if [ "$name" = fuzz_config ]; then
    seeds+=("$CBF_SRC/test/config_corpus" "$CBF_SRC/config" "$CBF_SRC/config/scenarios"
            "$CBF_SRC/config/joystick")
  fi
  if [ $explore = 1 ]; then
    run_seed=$(( $(od -An -N4 -tu4 /dev/urandom) % 2147483647 + 1 ))
    echo "== $name: exploring for ${seconds}s from seed $run_seed"
    limits=(-seed="$run_seed" -max_total_time="$seconds" -timeout=10 -jobs="$jobs"
            -workers="$jobs")
  else
    runs="${CBF_FUZZ_RUNS:-$(gating_runs "$name")}"
    echo "== $name: $runs executions from seed $seed"
    # What makes a run depend on more than the seed: -reload rereads the corpus on a timer;
    # -use_cmp feeds the operands of the code's comparisons back into the mutations, pointers
    # among them; and containers ordered by address (yaml-cpp's) take other paths when the
    # address layout changes, so it is fixed (no_aslr). A generous timeout: a loaded machine must
    # not turn a slow input into a finding.
    limits=(-seed="$seed" -runs="$runs" -reload=0 -use_cmp=0 -timeout=60)
  fi
  set +e
  "${no_aslr[@]}" "$bin" "${limits[@]}" -rss_limit_mb=2048 -max_len=8192 -print_final_stats=1 \
    -artifact_prefix="$out/$name/" "$out/$name/new" "${seeds[@]}" > "$out/$name/log.txt" 2>&1
  code=$?
  set -e
  grep -E "^stat::number_of_executed_units|^stat::new_units_added|^#[0-9]+.*DONE" \
    "$out/$name/log.txt" | tail -3 || true
  if [ $code -ne 0 ]; then
    echo "$name FAILED (exit $code): see $out/$name/log.txt" >&2
    grep -E "ERROR|SUMMARY|fuzz_[a-z_]+: |runtime error" "$out/$name/log.txt" | head -5 >&2 || true
    for f in "$out/$name"/crash-* "$out/$name"/leak-* "$out/$name"/timeout-* "$out/$name"/oom-*; do
      [ -e "$f" ] && report_input "$name" "$f"
    done
    status=1
  fi
done
exit $status
