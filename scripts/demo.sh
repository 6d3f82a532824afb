#!/usr/bin/env bash
# The main job: build cbf_teleop (installing what it needs) and fly the simulated closed loop —
# quadrotor_sim_node + rectifier_node + a scripted pilot — then print the flight summary.
#   ./scripts/demo.sh                                  # box, wall_pusher, 40 s
#   ./scripts/demo.sh scenario:=tube pilot:=circler duration_s:=60 rviz:=true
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
echo "== roslaunch cbf_teleop sim.launch ${args[*]}"
roslaunch cbf_teleop sim.launch "${args[@]}" summary_file:="$CBF_WS/flight_summary.txt"
echo "(summary also in $CBF_WS/flight_summary.txt)"
