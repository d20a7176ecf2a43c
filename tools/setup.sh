#!/usr/bin/env bash
# Installs every Debian 12 package evorec needs, then configures and builds it.
# Usage: tools/setup.sh [BUILD_DIR] [extra cmake arguments...]   (BUILD_DIR defaults to build)
set -euo pipefail
cd "$(dirname "$0")/.."
build_dir=${1:-build}
shift || true

packages=(build-essential cmake pkg-config libeigen3-dev libpcl-dev libflann-dev libnanoflann-dev
  ocl-icd-opencl-dev opencl-headers pocl-opencl-icd clinfo libgtest-dev libcli11-dev
  nlohmann-json3-dev libspdlog-dev libfmt-dev librandom123-dev python3-numpy python3-matplotlib
  python3-scipy libbullet-dev libpng-dev libfreetype-dev fonts-dejavu-core libjs-three
  python3-dev pybind11-dev python3-pytest python3-venv ccache)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  sudo=""
  [ "$(id -u)" -eq 0 ] || sudo=sudo
  echo "setup: installing ${missing[*]}" >&2
  $sudo apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq "${missing[@]}" >/dev/null
fi

cmake -S . -B "$build_dir" -DCMAKE_BUILD_TYPE=Release "$@" >/dev/null
cmake --build "$build_dir" -j"$(nproc)"
