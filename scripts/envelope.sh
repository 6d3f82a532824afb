#!/usr/bin/env bash
# The adversarial evaluation over the safety envelope with one command, on the lock-step core
# closed loop (no ROS master): for each scenario the falsifier searches stick sequences for the
# deepest exit (nominal vehicle, then under one perturbation drawn from the safety envelope's
# ranges), then the envelope run flies >= 10,000 flights over scenarios x pilots (wall_pusher,
# novice, circler, rammer, expert, bang_bang and the falsifier's worst flights) x perturbations
# drawn per flight, on both cores, and prints and writes the table by perturbation bin and the
# envelope edges.
#
#   ./scripts/envelope.sh                     # into /tmp/cbf_envelope: ~10-20 min on 2 free cores
#   ./scripts/envelope.sh -o DIR -n 20000 -b 4000 --no-build
#
# Options: -o DIR   output folder (worst_<scenario>.yaml, envelope.txt, flights.csv)
#          -n N     envelope flights (default 10000), -d S their length (default 30 s)
#          -b N     falsifier budget per scenario and perturbation (default 2000 flights)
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
build=1
while [ $# -gt 0 ]; do
  case "$1" in
    -o) out="$2"; shift 2 ;;
    -n) flights="$2"; shift 2 ;;
    -d) duration="$2"; shift 2 ;;
    -b) budget="$2"; shift 2 ;;
    -j) threads="$2"; shift 2 ;;
    -s) seed="$2"; shift 2 ;;
    --no-build) build=0; shift ;;
    -h|--help) sed -n '2,19p' "${BASH_SOURCE[0]}" | sed 's/^# \{0,1\}//'; exit 0 ;;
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
for scenario in box tube obstacle; do
  "$bin/falsify" --config-dir "$CBF_SRC/config" --scenario "$scenario" --budget "$budget" \
    --seed "$seed" --threads "$threads" --out "$out/worst_${scenario}.yaml" | tee "$out/falsify_${scenario}.txt"
  "$bin/falsify" --config-dir "$CBF_SRC/config" --scenario "$scenario" --budget "$budget" \
    --seed "$seed" --threads "$threads" --perturbation-seed "$seed" \
    --out "$out/worst_${scenario}_perturbed.yaml" | tee "$out/falsify_${scenario}_perturbed.txt"
  scripts+=("$out/worst_${scenario}.yaml" "$out/worst_${scenario}_perturbed.yaml")
done
"$bin/envelope" --config-dir "$CBF_SRC/config" --flights "$flights" --flight-s "$duration" \
  --seed "$seed" --threads "$threads" --scripts "$(IFS=,; echo "${scripts[*]}")" \
  --out "$out/envelope.txt" --csv "$out/flights.csv"
echo "envelope.sh: results in $out"
