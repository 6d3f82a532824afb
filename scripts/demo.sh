#!/usr/bin/env bash
# The main job: build cbf_teleop (installing what it needs) and fly the simulated closed loop —
# quadrotor_sim_node + rectifier_node + a scripted pilot — then print the flight summary.
#   ./scripts/demo.sh                                  # box, wall_pusher, 40 s, lock-step
#   ./scripts/demo.sh scenario:=tube pilot:=circler duration_s:=60 rviz:=true   # real time
# Without rviz it runs in lock-step simulated time (sim.launch lockstep:=true): the same flight on
# any machine, however loaded, in a few seconds. With rviz:=true it runs in real time to be
# watched; pass lockstep:= to choose.
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/common.sh"
cbf_install_deps
cbf_build
cbf_source
export ROS_HOME="${ROS_HOME:-$CBF_WS/ros_home}"
args=("$@")
have() { printf '%s\n' "${args[@]:-}" | grep -q "^$1:="; }
have scenario || args+=("scenario:=box")
have pilot || args+=("pilot:=wall_pusher")
have duration_s || args+=("duration_s:=40")
if ! have lockstep; then
  if printf '%s\n' "${args[@]}" | grep -q '^rviz:=true$'; then
    args+=("lockstep:=false")
  else
    args+=("lockstep:=true")
  fi
fi
echo "== roslaunch cbf_teleop sim.launch ${args[*]}"
roslaunch cbf_teleop sim.launch "${args[@]}" summary_file:="$CBF_WS/flight_summary.txt"
echo "(summary also in $CBF_WS/flight_summary.txt; roslaunch's red 'REQUIRED process" \
  "[quadrotor_sim_node] has died! process has finished cleanly' is how the flight ends)"
