#!/usr/bin/env bash
# Installs the dependencies, builds the examples and runs the main ones (reproduce: every
# result of the paper with summary.json and report.md; tracking, paper
# Figs. 10 and 12; frequency_response, Figs. 9 and 11; free_vibration, Fig. 5; identify,
# section 2.1; stiffness, the compliance at the TCP; design_study, sweeps and Monte Carlo),
# writing their CSV and PNG figures into results/ (or the folder given as the first
# argument).
# Usage: scripts/run-main.sh [OUT_DIR]
set -euo pipefail
cd "$(dirname "$0")/.."
out=${1:-results}

scripts/install-deps.sh

cmake -S . -B build -DCMAKE_BUILD_TYPE=Release
cmake --build build -j "$(nproc)"
build/examples/tracking --out "$out"
build/examples/frequency_response --out "$out"
build/examples/free_vibration --out "$out"
build/examples/identify --out "$out"
build/examples/stiffness --out "$out"
build/examples/design_study --out "$out"
build/examples/reproduce --out "$out"   # summary.json and report.md: paper against library
