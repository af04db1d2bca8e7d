#!/usr/bin/env bash
# Compiles each translation unit of the tree alone, one after the other, and prints its
# wall time and peak memory (GNU time), slowest first: what every file costs a build, and
# what a user's file pays for the headers it includes.
#
# Usage: scripts/compile-times.sh [options] [FILTER...]
#   --build-dir DIR   configure into DIR inside each checkout (default build-compile-times)
#   --cmake-args ARGS extra CMake arguments, one string (e.g. "-DCABLESTIFF_COMPILED=OFF")
#   --flags FLAGS     replace the build type's optimisation flags by FLAGS (e.g. "-O2")
#   --against TREE    also time the same files of another checkout (e.g. the commit
#                     before a change), each right after this tree's: on a machine whose
#                     speed drifts, the pairs are what compares
#   FILTER            only sources whose path contains one of these strings
# The table goes to standard output; with CABLESTIFF_TIMES_CSV=FILE also as CSV.
set -euo pipefail
cd "$(dirname "$0")/.."

build=build-compile-times
cmake_args=""
flags=""
against=""
filters=()
while [ $# -gt 0 ]; do
  case "$1" in
    --build-dir) build=$2; shift 2 ;;
    --cmake-args) cmake_args=$2; shift 2 ;;
    --flags) flags=$2; shift 2 ;;
    --against) against=$(cd "$2" && pwd); shift 2 ;;
    -h|--help) sed -n '2,15p' "$0"; exit 0 ;;
    *) filters+=("$1"); shift ;;
  esac
done
case "$build" in  # one folder per checkout, so that --against's tree gets its own
  /*|"") echo "compile-times: --build-dir names a folder inside each checkout (a relative path), got '$build'" >&2
         exit 2 ;;
esac
[ -x /usr/bin/time ] || { echo "compile-times: needs GNU time (Debian package: time)" >&2; exit 1; }

scratch=$(mktemp -d)
trap 'rm -rf "$scratch"' EXIT
root=$(pwd)

# The compile commands of a checkout, one line per file: directory, source, command.
commands() {  # commands TREE
  # shellcheck disable=SC2086  # cmake_args is a list of words
  rm -f "$1/$build/CMakeCache.txt"  # each run configures from its own arguments only
  cmake -S "$1" -B "$1/$build" -DCMAKE_BUILD_TYPE=Release -DCMAKE_EXPORT_COMPILE_COMMANDS=ON $cmake_args >/dev/null
  cmake -DFILE="$1/$build/compile_commands.json" -P "$root/scripts/compile-commands.cmake" 2>&1
}

# Compiles one file as its command says, into the scratch folder; prints "wall MB".
timed() {  # timed DIR COMMAND
  local cmd
  cmd=$(sed -E 's/ -o [^ ]+/ -o __OUT__/' <<<"$2")
  cmd=${cmd/__OUT__/$scratch/out.o}
  if [ -n "$flags" ]; then cmd=$(sed -E "s/ -O[0-3s]( |$)/ $flags /; s/ -g( |$)/ /" <<<"$cmd"); fi
  if ! (cd "$1" && /usr/bin/time -f "%e %M" -o "$scratch/time" bash -c "$cmd" >"$scratch/log" 2>&1); then
    echo "compile-times: compiling failed: $cmd" >&2
    cat "$scratch/log" >&2
    exit 1
  fi
  local wall kb
  read -r wall kb <"$scratch/time"
  echo "$wall $((kb / 1024))"
}

other_lines=""
[ -z "$against" ] || other_lines=$(commands "$against")
results=$scratch/results
: >"$results"
while IFS=$'\t' read -r dir src cmd; do
  [ -n "$src" ] || continue
  rel=${src#"$root"/}
  if [ ${#filters[@]} -gt 0 ]; then
    keep=0
    for f in "${filters[@]}"; do [[ "$rel" == *"$f"* ]] && keep=1; done
    [ $keep -eq 1 ] || continue
  fi
  row="$(timed "$dir" "$cmd")"
  if [ -n "$against" ]; then
    other=$(awk -F'\t' -v s="$against/$rel" '$2 == s' <<<"$other_lines")
    if [ -n "$other" ]; then
      IFS=$'\t' read -r odir _ ocmd <<<"$other"
      row="$row $(timed "$odir" "$ocmd")"
    else
      row="$row - -"
    fi
  fi
  echo "$row $rel" >>"$results"
done <<<"$(commands "$root")"

if [ -z "$against" ]; then
  printf '%9s %9s  %s\n' "wall [s]" "peak [MB]" "translation unit"
  sort -rn "$results" | awk '{printf "%9.1f %9d  %s\n", $1, $2, $3; s += $1} END {printf "%9.1f %9s  total (one core)\n", s, ""}'
else
  printf '%9s %9s %9s %9s  %s\n' "wall [s]" "peak [MB]" "against" "peak [MB]" "translation unit"
  sort -rn "$results" | awk '{printf "%9.1f %9d %9s %9s  %s\n", $1, $2, $3, $4, $5; s += $1; if ($3 != "-") o += $3}
                            END {printf "%9.1f %9s %9.1f %9s  total (one core)\n", s, "", o, ""}'
fi
if [ -n "${CABLESTIFF_TIMES_CSV:-}" ]; then
  { echo "wall [s],peak [MB]${against:+,against wall [s],against peak [MB]},translation unit"
    sort -rn "$results" | tr ' ' ','; } >"$CABLESTIFF_TIMES_CSV"
fi
