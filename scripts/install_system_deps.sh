#!/usr/bin/env bash
# Installs the Debian packages brickfit builds against (Debian 12 or 13, run as root).
# Quick when everything is already there: apt is only called for what is missing.
set -euo pipefail

packages=(
  build-essential cmake ninja-build pkg-config
  libpcl-dev libeigen3-dev libopencv-dev   # the C++ core
  libgtest-dev libbenchmark-dev            # C++ tests and microbenchmarks
  libegl1 libgl1-mesa-dri                  # pybullet's EGL renderer on the CPU (Mesa llvmpipe)
  graphviz                                 # pictures of the strategies' Petri nets
)
# A machine without a usable python3 venv (no pyenv) needs Debian's.
if ! python3 -c 'import venv, ensurepip' >/dev/null 2>&1; then
  packages+=(python3-venv python3-dev)
fi

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "system packages: all present"
  exit 0
fi
if [ "$(id -u)" -ne 0 ]; then
  echo "error: missing Debian packages (${missing[*]}); run this script as root" >&2
  exit 1
fi
echo "system packages: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
apt-get update -qq
apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
echo "system packages: done"
