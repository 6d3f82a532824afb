#!/bin/bash
# Runs compare_qp pinned to one core and writes its output, with the machine's load before and
# after, to $QP_COMPARE_RESULTS/<label>.txt (the input of make_tables.py).
#
#   ./run.sh [label] [compare_qp args...]     e.g. ./run.sh run1;  ./run.sh quick --calls 2000
#
#   QP_COMPARE_BUILD    where build.sh put compare_qp, default ${TMPDIR:-/tmp}/cbf_teleop_qp_compare/build
#   QP_COMPARE_RESULTS  output directory, default $QP_COMPARE_BUILD/results
#   QP_COMPARE_CPU      core to pin to (taskset -c), default 1
set -euo pipefail
B=${QP_COMPARE_BUILD:-${TMPDIR:-/tmp}/cbf_teleop_qp_compare/build}
OUT_DIR=${QP_COMPARE_RESULTS:-$B/results}
CPU=${QP_COMPARE_CPU:-1}
LABEL=${1:-run}
shift || true
if [ ! -x "$B/compare_qp" ]; then
  echo "error: $B/compare_qp not found; run build.sh first (same QP_COMPARE_BUILD)" >&2
  exit 1
fi
mkdir -p "$OUT_DIR"
OUT=$OUT_DIR/$LABEL.txt
{
  echo "# $(date -Is) host=$(hostname) cpu=$(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2)"
  echo "# uptime before: $(uptime)"
  echo "# command: taskset -c $CPU $B/compare_qp $*"
  taskset -c "$CPU" "$B/compare_qp" "$@"
  echo "# uptime after: $(uptime)"
} | tee "$OUT"
echo "wrote $OUT" >&2
