#!/usr/bin/env bash
# Reproduces the paper's evaluation (its Fig. 4-9) in simulation with one command: flies the
# scripted pilots (profiles x seeds: six pilots of different skill in the box and in the tube,
# three at the obstacle) with `roslaunch cbf_teleop sim.launch` while `rosbag record` records
# joy, pose, cmd_vel, the rectifier's status and config and the simulator's ground truth; replays
# every bag with rectifier_replay (which must reproduce the recorded commands bit for bit) into
# a CSV and a summary; and draws the figures and a results table into the output folder.
#
#   ./scripts/reproduce_paper.sh                 # figures into doc/figures/, 40 s flights
#   ./scripts/reproduce_paper.sh -o /tmp/figs -d 30 -j 3 --no-build
#
# Options: -o DIR   output folder for the PNGs and results.md (default: doc/figures)
#          -d S     length of each flight [s] (default 40; the pilots fly from 5.5 s on)
#          -j N     flights at a time, each on its own ROS master (default 3)
#          -w DIR   keep bags, CSVs, summaries and logs there (default: a temporary folder)
#          --no-build  use the workspace already sourced (or $CBF_WS) without building
#          --replay-only  fly nothing: replay the bags already in -w DIR and draw (a regression
#                      check of a new version against old flights)
# Each flight runs on a private master at port $CBF_PORT_BASE + slot (default 11511...).
# Exit code 0 when every flight replayed bit for bit, 1 otherwise (the figures are drawn anyway).
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/common.sh"

out="$CBF_SRC/doc/figures"
duration=40
parallel=3
work=""
build=1
replay_only=0
port_base="${CBF_PORT_BASE:-11511}"
while [ $# -gt 0 ]; do
  case "$1" in
    -o) out="$2"; shift 2 ;;
    -d) duration="$2"; shift 2 ;;
    -j) parallel="$2"; shift 2 ;;
    -w) work="$2"; shift 2 ;;
    --no-build) build=0; shift ;;
    --replay-only) replay_only=1; shift ;;
    -h|--help) sed -n '2,23p' "${BASH_SOURCE[0]}" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "reproduce_paper.sh: unknown argument $1 (see --help)" >&2; exit 1 ;;
  esac
done

if [ "$build" -eq 1 ]; then
  cbf_install_deps
  cbf_build
fi
if [ "$build" -eq 1 ] || [ -f "$CBF_WS/devel/setup.bash" ]; then cbf_source; fi
replay_bin="$(catkin_find cbf_teleop rectifier_replay 2>/dev/null | head -n 1 || true)"
if [ -z "$replay_bin" ]; then
  echo "reproduce_paper.sh: rectifier_replay not found: build first (or drop --no-build)" >&2
  exit 1
fi
plot="$CBF_SRC/scripts/plot_flight.py"
# The recorder itself (the `rosbag record` wrapper trips over SIGINT in Debian's rosbag).
record_bin="$(catkin_find rosbag record 2>/dev/null | head -n 1 || true)"
record=("$record_bin")
[ -n "$record_bin" ] || record=(rosbag record)

if [ "$replay_only" -eq 1 ] && [ -z "$work" ]; then
  echo "reproduce_paper.sh: --replay-only needs -w DIR with the bags of an earlier run" >&2
  exit 1
fi
if [ -z "$work" ]; then
  work="$(mktemp -d "${TMPDIR:-/tmp}/cbf_paper.XXXXXX")"
  trap 'rm -rf "$work"' EXIT
fi
mkdir -p "$work/bags" "$work/csv" "$work/logs" "$out"
export ROS_HOME="$work/ros_home"

# scenario pilot seed
FLIGHTS=(
  "box expert 1" "box expert 2" "box circler 1" "box novice 1" "box novice 2" "box wall_pusher 1"
  "tube expert 1" "tube expert 2" "tube circler 1" "tube novice 1" "tube novice 2"
  "tube wall_pusher 1"
  "obstacle expert 1" "obstacle novice 1" "obstacle rammer 1"
)
TOPICS=(/joy /pose /cmd_vel /rectifier_node/status /rectifier_node/config /ground_truth)

wait_until() {  # seconds command...
  local deadline=$((SECONDS + $1)); shift
  until "$@" >/dev/null 2>&1; do
    [ $SECONDS -ge $deadline ] && return 1
    sleep 0.2
  done
}

has_node() {
  local nodes
  nodes="$(rosnode list 2>/dev/null)" || return 1
  grep -qx "$1" <<<"$nodes"
}

replay() {  # slot name pilot seed
  local slot=$1 name=$2 pilot=$3 seed=$4
  local log="$work/logs/$name"
  local rc=0
  "$replay_bin" "$work/bags/$name.bag" --csv "$work/csv/$name.csv" \
    --summary "$work/csv/$name.yaml" --label "$pilot s$seed" --no-progress \
    >"$log.replay.log" 2>&1 || rc=$?
  case $rc in
    0) echo "[slot $slot] $name: replayed bit for bit ($(grep -o '[0-9]* ticks' "$log.replay.log" | head -n 1))" ;;
    2) echo "[slot $slot] $name: REPLAY MISMATCH: $(grep MISMATCH "$log.replay.log")" >&2 ;;
    *) echo "[slot $slot] $name: replay failed: $(tail -n 1 "$log.replay.log")" >&2 ;;
  esac
  echo "$rc" >"$log.replay.rc"
}

fly() {  # slot scenario pilot seed
  local slot=$1 scenario=$2 pilot=$3 seed=$4
  local name="${scenario}_${pilot}_${seed}"
  local log="$work/logs/$name"
  local port=$((port_base + slot))
  if [ "$replay_only" -eq 1 ]; then
    replay "$slot" "$name" "$pilot" "$seed"
    return 0
  fi
  export ROS_MASTER_URI="http://localhost:$port"
  echo "[slot $slot] $name: flying ${duration} s"
  rosmaster --core -p "$port" >"$log.master.log" 2>&1 &
  local core=$!
  if ! wait_until 30 rosnode list; then
    echo "[slot $slot] $name: no ROS master on port $port (see $log.master.log)" >&2
    kill -TERM "$core" 2>/dev/null || true; wait "$core" 2>/dev/null || true
    return 0
  fi
  "${record[@]}" -O "$work/bags/$name.bag" "${TOPICS[@]}" __name:=paper_recorder \
    >"$log.record.log" 2>&1 &
  local rec=$!
  wait_until 20 has_node /paper_recorder || true
  sleep 0.5  # its subscriptions are made right after it registers
  roslaunch cbf_teleop sim.launch scenario:="$scenario" pilot:="$pilot" seed:="$seed" \
    duration_s:="$duration" output:=log >"$log.launch.log" 2>&1 || true
  kill -INT "$rec" 2>/dev/null || true
  wait "$rec" 2>/dev/null || true
  # (a background job of a script ignores SIGINT unless it installs a handler: rosmaster
  # does not, roscpp nodes such as the recorder do)
  kill -TERM "$core" 2>/dev/null || true
  wait "$core" 2>/dev/null || true
  replay "$slot" "$name" "$pilot" "$seed"
}

run_slot() {  # slot: flies every parallel-th flight from its index
  local slot=$1 i
  for ((i = slot; i < ${#FLIGHTS[@]}; i += parallel)); do
    # shellcheck disable=SC2086
    fly "$slot" ${FLIGHTS[$i]}
  done
}

start=$SECONDS
if [ "$replay_only" -eq 1 ]; then
  echo "== replaying the ${#FLIGHTS[@]} bags in $work/bags"
else
  echo "== ${#FLIGHTS[@]} flights of ${duration} s, $parallel at a time (work folder $work)"
fi
pids=()
for ((s = 0; s < parallel; ++s)); do
  run_slot "$s" &
  pids+=($!)
done
for p in "${pids[@]}"; do wait "$p"; done
echo "== done with the flights in $((SECONDS - start)) s"

# Outputs of one scenario in the order of FLIGHTS: files scenario extension
files() {
  local f parts
  for f in "${FLIGHTS[@]}"; do
    read -r -a parts <<<"$f"
    [ "${parts[0]}" = "$1" ] || continue
    local path="$work/csv/${parts[0]}_${parts[1]}_${parts[2]}.$2"
    if [ -f "$path" ]; then echo "$path"; fi
  done
}
py=/usr/bin/python3
draw() { "$py" "$plot" "$@" || echo "reproduce_paper.sh: plot_flight.py $1 failed" >&2; }
mapfile -t box_csv < <(files box csv)
mapfile -t tube_csv < <(files tube csv)
mapfile -t obstacle_csv < <(files obstacle csv)
mapfile -t box_yaml < <(files box yaml)
mapfile -t tube_yaml < <(files tube yaml)
mapfile -t all_yaml < <(files box yaml; files tube yaml; files obstacle yaml)
echo "== figures into $out"
if [ -f "$work/csv/box_wall_pusher_1.csv" ]; then
  draw inputs "$work/csv/box_wall_pusher_1.csv" -o "$out/fig4_inputs_box_wall_pusher.png"
fi
if [ -f "$work/csv/box_novice_1.csv" ]; then
  draw inputs "$work/csv/box_novice_1.csv" -o "$out/fig4_inputs_box_novice.png"
fi
if [ ${#box_csv[@]} -gt 0 ]; then draw box "${box_csv[@]}" -o "$out/fig5_box.png"; fi
if [ ${#tube_csv[@]} -gt 0 ]; then draw tube "${tube_csv[@]}" -o "$out/fig6_tube.png"; fi
if [ ${#obstacle_csv[@]} -gt 0 ]; then
  draw obstacle "${obstacle_csv[@]}" -o "$out/fig7_obstacle.png"
fi
if [ ${#box_yaml[@]} -gt 0 ]; then
  draw expertise "${box_yaml[@]}" -o "$out/fig8_expertise_box.png" \
    --title "Expertise (eq. 21) per pilot in the virtual box (smaller is better)"
fi
if [ ${#tube_yaml[@]} -gt 0 ]; then
  draw expertise "${tube_yaml[@]}" --compare "${box_yaml[@]}" -o "$out/fig9_expertise_tube.png" \
    --name tube --compare-name box \
    --title "Expertise (eq. 21) per pilot in the virtual tube, next to the box (smaller is better)"
fi

# A table of every flight.
"$py" - "$out/results.md" "${all_yaml[@]}" <<'EOF'
import sys, yaml
out, paths = sys.argv[1], sys.argv[2:]
lines = ["| scenario | pilot | replay | armed [s] | overridden | deepest violation, truth [m] |"
         " expertise roll [rad²] | pitch [rad²] | thrust [N²] | total [(m/s²)²] |",
         "|---|---|---|---|---|---|---|---|---|---|"]
for p in paths:
    s = yaml.safe_load(open(p))
    m, e, c = s["summary"], s["summary"]["expertise"], s["comparison"]
    truth = m.get("truth", {}).get("deepest_violation_m", float("nan"))
    lines.append("| %s | %s | %s (%d ticks) | %.1f | %.1f %% | %.4f | %.3g | %.3g | %.3g | %.3g |" % (
        s["scenario"], s["label"], c["result"], c["ticks_compared"], m["armed_s"],
        100 * m["fraction_overridden"], truth, e["roll_rad2"], e["pitch_rad2"], e["thrust_n2"],
        e["total_acceleration_m2ps4"]))
open(out, "w").write("\n".join(lines) + "\n")
print("wrote", out)
EOF

failed=0
for f in "${FLIGHTS[@]}"; do
  read -r -a parts <<<"$f"
  rc_file="$work/logs/${parts[0]}_${parts[1]}_${parts[2]}.replay.rc"
  if [ ! -f "$rc_file" ] || [ "$(cat "$rc_file")" != "0" ]; then failed=$((failed + 1)); fi
done
echo "== done in $((SECONDS - start)) s: $((${#FLIGHTS[@]} - failed)) of ${#FLIGHTS[@]} flights replayed bit for bit"
[ "$failed" -eq 0 ]
