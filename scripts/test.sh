#!/usr/bin/env bash
# Installs the dependencies, builds with warnings as errors, runs every test, then runs
# the fast unit tests (label "unit") a second time under AddressSanitizer +
# UndefinedBehaviorSanitizer. Usage: scripts/test.sh   (from anywhere in the checkout)
set -euo pipefail
cd "$(dirname "$0")/.."
jobs=$(nproc)

scripts/install-deps.sh

cmake -S . -B build -DCMAKE_BUILD_TYPE=Release -DCABLESTIFF_WARNINGS_AS_ERRORS=ON
cmake --build build -j "$jobs"
ctest --test-dir build --output-on-failure -j "$jobs"

cmake -S . -B build-sanitize -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCABLESTIFF_WARNINGS_AS_ERRORS=ON \
  -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O2 -g1 -DNDEBUG" \
  -DCABLESTIFF_SANITIZE=ON -DCABLESTIFF_BUILD_EXAMPLES=OFF -DCABLESTIFF_INSTALL=OFF
cmake --build build-sanitize -j "$jobs"
ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
  ctest --test-dir build-sanitize --output-on-failure -j "$jobs" -L unit
