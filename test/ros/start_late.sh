#!/usr/bin/env bash
# launch-prefix for rostests: start the node a given number of (wall) seconds late, as a node
# that loads slowly on a busy machine would.   start_late.sh SECONDS COMMAND [ARG ...]
set -euo pipefail
sleep "$1"
shift
exec "$@"
