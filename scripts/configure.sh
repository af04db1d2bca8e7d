#!/usr/bin/env bash
# Configures the build folder (default build) with the settings both scripts/run-main.sh
# and scripts/test.sh use, so that either reuses what the other built: Release, warnings
# as errors, the compiled mode (cablestiff::compiled) for the project's own programs. -O2,
# Debian's level for its packages: a tenth less compile time than CMake's -O3 for Release,
# the same results bit for bit and the benchmarks within their spread (docs/performance.md).
# Usage: scripts/configure.sh [BUILD_DIR] [extra CMake arguments...]
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build}
shift || true
cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=Release -DCMAKE_CXX_FLAGS_RELEASE="-O2 -DNDEBUG" \
  -DCABLESTIFF_WARNINGS_AS_ERRORS=ON -DCABLESTIFF_COMPILED=ON "$@"
