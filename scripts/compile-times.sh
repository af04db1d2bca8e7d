#!/usr/bin/env bash
# Compiles each translation unit of the tree alone, one after the other, and prints its
# wall time and peak memory (GNU time), slowest first: what every file costs a build, and
# what a user's file pays for the headers it includes.
#
# Usage: scripts/compile-times.sh [options] [FILTER...]
#   --build-dir DIR   configure into DIR (default build-compile-times)
#   --cmake-args ARGS extra CMake arguments, one string (e.g. "-DCABLESTIFF_COMPILED=OFF")
#   --flags FLAGS     replace the build type's optimisation flags by FLAGS (e.g. "-O2")
#   FILTER            only sources whose path contains one of these strings
# The table goes to standard output; with CABLESTIFF_TIMES_CSV=FILE also as CSV.
set -euo pipefail
cd "$(dirname "$0")/.."

build=build-compile-times
cmake_args=""
flags=""
filters=()
while [ $# -gt 0 ]; do
  case "$1" in
    --build-dir) build=$2; shift 2 ;;
    --cmake-args) cmake_args=$2; shift 2 ;;
    --flags) flags=$2; shift 2 ;;
    -h|--help) sed -n '2,12p' "$0"; exit 0 ;;
    *) filters+=("$1"); shift ;;
  esac
done
[ -x /usr/bin/time ] || { echo "compile-times: needs GNU time (Debian package: time)" >&2; exit 1; }

# shellcheck disable=SC2086  # cmake_args is a list of words
cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=Release -DCMAKE_EXPORT_COMPILE_COMMANDS=ON $cmake_args >/dev/null
lines=$(cmake -DFILE="$build/compile_commands.json" -P scripts/compile-commands.cmake 2>&1)

scratch=$(mktemp -d)
trap 'rm -rf "$scratch"' EXIT
results=$scratch/results
: >"$results"
root=$(pwd)
while IFS=$'\t' read -r dir src cmd; do
  [ -n "$src" ] || continue
  if [ ${#filters[@]} -gt 0 ]; then
    keep=0
    for f in "${filters[@]}"; do [[ "$src" == *"$f"* ]] && keep=1; done
    [ $keep -eq 1 ] || continue
  fi
  # The same command, writing its object into the scratch folder.
  cmd=$(sed -E 's/ -o [^ ]+/ -o __OUT__/' <<<"$cmd")
  cmd=${cmd/__OUT__/$scratch/out.o}
  if [ -n "$flags" ]; then cmd=$(sed -E "s/ -O[0-3s]( |$)/ $flags /; s/ -g( |$)/ /" <<<"$cmd"); fi
  if ! (cd "$dir" && /usr/bin/time -f "%e %M" -o "$scratch/time" bash -c "$cmd" >"$scratch/log" 2>&1); then
    echo "compile-times: compiling $src failed:" >&2
    cat "$scratch/log" >&2
    exit 1
  fi
  read -r wall kb <"$scratch/time"
  printf '%s %s %s\n' "$wall" "$((kb / 1024))" "${src#"$root"/}" >>"$results"
done <<<"$lines"

total=$(awk '{s += $1} END {printf "%.1f", s}' "$results")
printf '%9s %9s  %s\n' "wall [s]" "peak [MB]" "translation unit"
sort -rn "$results" | awk '{printf "%9.1f %9d  %s\n", $1, $2, $3}'
printf '%9s %9s  %s\n' "$total" "" "total (one core)"
if [ -n "${CABLESTIFF_TIMES_CSV:-}" ]; then
  { echo "wall [s],peak [MB],translation unit"; sort -rn "$results" | tr ' ' ','; } >"$CABLESTIFF_TIMES_CSV"
fi
