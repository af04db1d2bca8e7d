#!/usr/bin/env bash
# Builds the libFuzzer targets (fuzz/, clang with AddressSanitizer and
# UndefinedBehaviorSanitizer) in build-fuzz, writes their seeds, and runs each target,
# as many at once as there are cores. A target fails on a sanitizer report, a crash, a
# hang (10 s), or a violated check (fuzz/fuzz_check.hpp). Prints each target's figures.
# Usage: scripts/fuzz.sh [--runs N | --time SECONDS] [TARGET...]   (default: --time 30, all)
set -euo pipefail
cd "$(dirname "$0")/.."
usage() { echo "usage: scripts/fuzz.sh [--runs N | --time SECONDS] [TARGET...]" >&2; exit 2; }
all=(fuzz_parameters_json fuzz_mechanism_json fuzz_csv fuzz_beam_identification fuzz_drive_identification)
limit="-max_total_time=30"
chosen=()
while [ $# -gt 0 ]; do
  case "$1" in
    --runs) [ $# -ge 2 ] || usage; limit="-runs=$2"; shift 2 ;;
    --time) [ $# -ge 2 ] || usage; limit="-max_total_time=$2"; shift 2 ;;
    fuzz_*) [[ " ${all[*]} " == *" $1 "* ]] || { echo "fuzz.sh: no target $1 (${all[*]})" >&2; exit 2; }
            chosen+=("$1"); shift ;;
    *) usage ;;
  esac
done
build=build-fuzz
mkdir -p "$build"
CXX=${CXX_FUZZ:-clang++} cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=Release -DCMAKE_CXX_FLAGS_RELEASE="-O1 -DNDEBUG" \
  -DCABLESTIFF_BUILD_FUZZERS=ON -DCABLESTIFF_COMPILED=OFF -DCABLESTIFF_BUILD_TESTS=OFF \
  -DCABLESTIFF_BUILD_EXAMPLES=OFF -DCABLESTIFF_BUILD_BENCHMARKS=OFF -DCABLESTIFF_INSTALL=OFF \
  -DCABLESTIFF_WARNINGS_AS_ERRORS=ON > "$build/configure.log"
cmake --build "$build" -j "$(nproc)"
"$build/fuzz/make_seeds" "$build/seeds"

# target and its largest input [bytes]: the JSON ones must reach nesting deeper than a
# recursive parser survives under ASan (about 8,000 levels).
targets=()
for entry in fuzz_parameters_json:262144 fuzz_mechanism_json:262144 fuzz_csv:65536 fuzz_beam_identification:65536 fuzz_drive_identification:65536; do
  if [ ${#chosen[@]} -eq 0 ] || [[ " ${chosen[*]} " == *" ${entry%%:*} "* ]]; then targets+=("$entry"); fi
done
run() {  # run TARGET MAX_LEN: one libFuzzer run, its log in build-fuzz/TARGET.log
  local t=$1 len=$2 dir="$build/corpus/$1"
  mkdir -p "$dir" "$build/findings"
  "$build/fuzz/$t" "$limit" -max_len="$len" -timeout=10 -rss_limit_mb=2048 -print_final_stats=1 \
    -artifact_prefix="$build/findings/$t-" "$dir" "$build/seeds/$t" > "$build/$t.log" 2>&1
}
pids=() names=()
for entry in "${targets[@]}"; do
  while [ "$(jobs -rp | wc -l)" -ge "$(nproc)" ]; do sleep 1; done
  run "${entry%%:*}" "${entry##*:}" &
  pids+=($!) names+=("${entry%%:*}")
done
status=0
set +o pipefail  # the report below greps logs that may lack a line
for k in "${!pids[@]}"; do
  t=${names[$k]}
  if wait "${pids[$k]}"; then result=ok; else result=FAILED status=1; fi
  runs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$build/$t.log" | tail -1)
  secs=$(sed -n 's/^Done [0-9]* runs in \([0-9]*\) second.*/\1/p' "$build/$t.log" | tail -1)
  rate=$(sed -n 's/^stat::average_exec_per_sec: *//p' "$build/$t.log" | tail -1)
  cov=$(grep -o 'cov: [0-9]*' "$build/$t.log" | tail -1 || true)
  echo "fuzz.sh: $t: $result, ${runs:-?} inputs in ${secs:-?} s (${rate:-?}/s), $cov, corpus $(ls "$build/corpus/$t" | wc -l) files"
  if [ "$result" = FAILED ]; then
    grep -E "ERROR|SUMMARY|fuzz check|runtime error|what\(\)|Test unit written" "$build/$t.log" | head -20 || true
  fi
done
exit $status
