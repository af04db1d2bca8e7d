#!/usr/bin/env bash
# Installs the Debian packages cablestiff needs to build, test and run its examples.
#   core:      cmake, g++, Eigen 3.4 (libeigen3-dev)
#   io/json:   nlohmann-json3-dev (the parameters file; header-only, MIT)
#   cvode:     SUNDIALS 6.4 (libsundials-dev)
#   tests:     GoogleTest (libgtest-dev)
#   examples:  libcli11-dev (their command lines; header-only, BSD-3), gnuplot-nox (PNG
#              figures; the examples still write CSV without it)
#   bench/:    libbenchmark-dev (Google Benchmark)
#   --checks:  also clang and its libFuzzer runtime (libclang-rt-dev), for what
#              scripts/test.sh checks beyond the build: every header alone with clang++,
#              the fuzz targets (scripts/fuzz.sh)
# Usage: scripts/install-deps.sh [--checks]   (as root, or with sudo available)
set -euo pipefail

packages=(cmake g++ make libeigen3-dev nlohmann-json3-dev libsundials-dev libgtest-dev libcli11-dev gnuplot-nox
          libbenchmark-dev)
if [ "${1:-}" = "--checks" ]; then
  packages+=(clang libclang-rt-dev)
fi

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ "${#missing[@]}" -eq 0 ]; then
  echo "install-deps: all packages present"
  exit 0
fi

as_root=()
[ "$(id -u)" -eq 0 ] || as_root=(sudo)
export DEBIAN_FRONTEND=noninteractive
"${as_root[@]}" apt-get update -q
"${as_root[@]}" apt-get install -y -q --no-install-recommends "${missing[@]}"
