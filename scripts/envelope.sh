#!/usr/bin/env bash
# The adversarial evaluation of the target envelope with one command, on the lock-step core
# closed loop (no ROS master): for each scenario the falsifier searches stick sequences and mocap
# outages for the worst flight (a crash, else the deepest exit) on the nominal vehicle and under
# the perturbations of seeds 1..P drawn inside the target envelope (and, with -w, the same with
# the sticks read against the nearest wall), then the envelope run flies >= 10,000 flights over
# scenarios x pilots (wall_pusher, novice, circler, rammer, expert, trimming_expert, bang_bang,
# yawing_slammer and the falsifier's worst flights) x perturbations drawn per flight inside the
# target, on both cores, and prints and writes the table by perturbation bin, the override share
# against the distance to the nearest wall and the envelope edges; last, the falsifier's worst
# flight of every run, one line each.
#
#   ./scripts/envelope.sh                     # into /tmp/cbf_envelope: ~30-40 min on 2 free cores
#   ./scripts/envelope.sh -o DIR -n 20000 -b 4000 -w --no-build
#
# Options: -o DIR   output folder (worst_<scenario>_<perturbation>.yaml, envelope.txt, flights.csv)
#          -n N     envelope flights (default 10000), -d S their length (default 30 s)
#          -b N     falsifier budget per scenario and perturbation (default 2000 flights)
#          -p P     perturbation seeds 1..P besides the nominal vehicle (default 5)
#          -w       also search wall-relative sticks (falsify --wall-relative 1)
#          -r R     ranges the envelope draws from: target (default) or safety (beyond the target)
#          -j N     threads (default 2), -s S seed (default 1)
#          --no-build  use the workspace in $CBF_WS as it is
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/common.sh"

out="${TMPDIR:-/tmp}/cbf_envelope"
flights=10000
duration=30
budget=2000
threads=2
seed=1
perturbations=5
wall=0
ranges=target
build=1
while [ $# -gt 0 ]; do
  case "$1" in
    -o) out="$2"; shift 2 ;;
    -n) flights="$2"; shift 2 ;;
    -d) duration="$2"; shift 2 ;;
    -b) budget="$2"; shift 2 ;;
    -j) threads="$2"; shift 2 ;;
    -s) seed="$2"; shift 2 ;;
    -p) perturbations="$2"; shift 2 ;;
    -w) wall=1; shift ;;
    -r) ranges="$2"; shift 2 ;;
    --no-build) build=0; shift ;;
    -h|--help) sed -n '2,25p' "${BASH_SOURCE[0]}" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "envelope.sh: unknown argument $1 (see --help)" >&2; exit 1 ;;
  esac
done

if [ "$build" -eq 1 ]; then
  cbf_install_deps
  cbf_build falsify envelope
fi
bin="$CBF_WS/devel/lib/cbf_teleop"
mkdir -p "$out"
scripts=()
modes=(0)
[ "$wall" -eq 1 ] && modes+=(1)
for scenario in box tube obstacle; do
  for mode in "${modes[@]}"; do
    for p in nominal $(seq 1 "$perturbations"); do
      name="${scenario}_${p}"
      [ "$mode" -eq 1 ] && name="${name}_wall"
      extra=()
      [ "$p" != nominal ] && extra=(--perturbation-seed "$p")
      "$bin/falsify" --config-dir "$CBF_SRC/config" --scenario "$scenario" --budget "$budget" \
        --seed "$seed" --threads "$threads" --wall-relative "$mode" "${extra[@]}" \
        --out "$out/worst_${name}.yaml" > "$out/falsify_${name}.txt"
      scripts+=("$out/worst_${name}.yaml")
    done
  done
done
"$bin/envelope" --config-dir "$CBF_SRC/config" --flights "$flights" --flight-s "$duration" \
  --seed "$seed" --threads "$threads" --ranges "$ranges" --scripts "$(IFS=,; echo "${scripts[*]}")" \
  --out "$out/envelope.txt" --csv "$out/flights.csv"
echo "envelope.sh: the falsifier's worst flights (budget $budget, seed $seed):"
for f in "$out"/falsify_*.txt; do
  name=$(basename "$f" .txt)
  echo "  ${name#falsify_}: $(grep '^worst:' "$f" | sed 's/^worst: //')"
done
echo "envelope.sh: results in $out"
