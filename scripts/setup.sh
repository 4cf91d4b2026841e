#!/usr/bin/env bash
# Installs the Debian packages breaksim needs (only those missing), then configures and
# builds in ./build (Release). Idempotent: a second run installs nothing and rebuilds nothing.
set -euo pipefail
cd "$(dirname "$0")/.."

packages=(
  build-essential cmake pkg-config
  libbullet-dev voro++-dev libeigen3-dev libassimp-dev libosmesa6-dev libgl-dev
  libgtest-dev libbenchmark-dev libpng-dev libboost-dev
  libcli11-dev libtomlplusplus-dev nlohmann-json3-dev libplplot-dev
  plplot-driver-cairo fonts-dejavu-core
  libopenmpi-dev openmpi-bin
  clang clang-format-14
  pybind11-dev python3-dev python3-venv python3-numpy python3-scipy python3-pytest
)

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if ((${#missing[@]})); then
  echo "setup: installing ${missing[*]}" >&2
  SUDO=""
  if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >&2
fi

jobs=$(nproc 2>/dev/null || echo 2)
if [ ! -f build/CMakeCache.txt ]; then
  cmake -S . -B build -DCMAKE_BUILD_TYPE=Release >&2
fi
cmake --build build -j"$jobs" >&2
