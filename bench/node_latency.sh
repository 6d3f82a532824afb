#!/usr/bin/env bash
# The table of bench/node_latency.py: pose → cmd_vel latency and CPU of the bare relay
# (bench_relay_node) and of rectifier_node (trigger pose and timer, with and without a ~status
# subscriber) at 100 and 500 Hz mocap, on a private ROS master. A benchmark, not a test.
#   bench/node_latency.sh [SECONDS]        # default 20 s per line; CBF_WS as for the build
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/../scripts/common.sh"
cbf_source
seconds="${1:-20}"
port="${CBF_BENCH_PORT:-11611}"
export ROS_MASTER_URI="http://localhost:$port"
if rosnode list >/dev/null 2>&1; then
  echo "node_latency.sh: a ROS master already runs on port $port (CBF_BENCH_PORT=...)" >&2
  exit 1
fi
log="$(mktemp -d "${TMPDIR:-/tmp}/node_latency.XXXXXX")"
rosmaster --core -p "$port" >"$log/master.log" 2>&1 &
master=$!
trap 'kill -TERM $master 2>/dev/null || true; wait $master 2>/dev/null || true' EXIT
until rosnode list >/dev/null 2>&1; do sleep 0.2; done
bench="$CBF_SRC/bench/node_latency.py"
py=/usr/bin/python3
nice=""
[ "$(id -u)" -eq 0 ] && nice="nice -n -10"

run() {  # name rate_hz [--status] -- command...
  local node=$1 rate=$2 extra=$3; shift 4
  "$@" >"$log/node.log" 2>&1 &
  local pid=$!
  sleep 1
  # The client above the load (as root): a pose stream that stalls for pose_timeout_s would
  # make the node fail safe and disarm in the middle of the measurement.
  $nice "$py" "$bench" "$rate" "$seconds" --node "$node" $extra || true
  kill -TERM "$pid" 2>/dev/null || true  # (roslaunch ignores SIGINT in a background job)
  wait "$pid" 2>/dev/null || true
}

relay="$CBF_WS/devel/lib/cbf_teleop/bench_relay_node"
for rate in 100 500; do
  run relay "$rate" "" -- "$relay"
  for trigger in pose timer; do
    for extra in "" "--status"; do
      echo -n "trigger $trigger: "
      run rectifier "$rate" "$extra" -- roslaunch cbf_teleop rectifier.launch scenario:=box \
        trigger:="$trigger" output:=log
    done
  done
done
rm -rf "$log"
