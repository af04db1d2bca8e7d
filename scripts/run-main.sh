#!/usr/bin/env bash
# Installs the dependencies, builds the examples and runs the main ones (reproduce: every
# result of the paper with summary.json and report.md; tracking, paper
# Figs. 10 and 12; frequency_response, Figs. 9 and 11; free_vibration, Fig. 5; identify,
# section 2.1; stiffness, the compliance at the TCP; design_study, sweeps and Monte Carlo;
# mechanisms, the stand, the M-mode cantilever and the four-cable quill side by side),
# writing their CSV and PNG figures into results/ (or the folder given as the first
# argument). Builds only these programs; scripts/test.sh builds the rest in the same
# folder.
# Usage: scripts/run-main.sh [OUT_DIR]
set -euo pipefail
cd "$(dirname "$0")/.."
out=${1:-results}
examples=(tracking frequency_response free_vibration identify stiffness design_study mechanisms reproduce)

scripts/install-deps.sh

scripts/configure.sh build
cmake --build build -j "$(nproc)" --target "${examples[@]}"
for e in "${examples[@]}"; do
  build/examples/"$e" --out "$out"   # reproduce last: summary.json and report.md, paper against library
done
