#!/usr/bin/env bash
# Installs what a fresh Debian 12 machine lacks (as root, from Debian's packages), then configures
# and builds mdem in ./build (Release, -O3, -march=native) with clang 16 and its OpenMP runtime
# (libomp): on this project's hosts its cycle is 1.2-1.3x g++ 12's with libgomp, the same bits
# (docs/performance.md). Safe to run again: it only installs missing packages and rebuilds what
# changed; a ./build configured before keeps its compiler.
#   scripts/setup.sh [extra cmake -D options]
#   CXX=g++ scripts/setup.sh      # a new ./build with another compiler
set -euo pipefail
cd "$(dirname "$0")/.."

packages=(cmake make g++ clang-16 libomp-16-dev libeigen3-dev libvtk9-dev libgtest-dev libbenchmark-dev
          libtomlplusplus-dev libcli11-dev voro++-dev libhwy-dev
          snakemake python3-matplotlib)  # the studies (workflow/Snakefile) and their charts
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "setup: installing ${missing[*]}"
  if [ "$(id -u)" -ne 0 ]; then sudo=sudo; else sudo=; fi
  $sudo apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi

if [ ! -f build/CMakeCache.txt ] && [ -z "${CXX:-}" ]; then
  export CXX=clang++-16
fi
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release "$@" >/dev/null
echo "setup: building with $(sed -n 's/^CMAKE_CXX_COMPILER:[A-Z]*=//p' build/CMakeCache.txt)"
cmake --build build -j"$(nproc)"
