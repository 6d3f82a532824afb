#!/usr/bin/env bash
# Sourced by scripts/common.sh and scripts/get_drivers.sh.

# Installs those of the given Debian packages that are missing: the package lists first (a fresh
# image has none, and apt-get install then says "Unable to locate package"), nothing at all when
# every package is there (no network needed then). As root, or through sudo.
cbf_apt_install() {
  local missing=()
  for p in "$@"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q 'install ok installed' || missing+=("$p")
  done
  [ ${#missing[@]} -eq 0 ] && return 0
  echo "cbf_teleop: installing ${missing[*]}" >&2
  local sudo=""
  [ "$(id -u)" -ne 0 ] && sudo="sudo"
  $sudo apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}"
}
