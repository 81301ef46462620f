#!/usr/bin/env bash
# Builds the libFuzzer harnesses (fuzz/, clang-16 with ASan + UBSan) in ./build-fuzz and runs
# each on a copy of its seed corpus (fuzz/corpus/NAME): FUZZ_RUNS inputs (about a minute
# each here) from the fixed FUZZ_SEED, so that a run is the same on every machine, and at
# most FUZZ_SECONDS. A crash, a sanitizer report, a leak or a timeout fails the run; the input
# is kept as build-fuzz/artifacts/NAME-crash-* (or -timeout-, -oom-, -leak-). FUZZ_SEED=0
# explores anew.
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${FUZZ_SECONDS:-120}
seed=${FUZZ_SEED:-1}
declare -A runs=([text_table]=${FUZZ_RUNS:-30000} [npy]=${FUZZ_RUNS:-60000} [calibration_json]=${FUZZ_RUNS:-150000} [log]=${FUZZ_RUNS:-10000})
CC=clang-16 CXX=clang++-16 cmake -S fuzz -B build-fuzz >/dev/null
cmake --build build-fuzz -j2
mkdir -p build-fuzz/artifacts
# Each harness is one process on one core: two at a time, the machine's two cores.
fuzz_one() {
  local name=$1 work=build-fuzz/corpus/$1
  rm -rf "$work" && mkdir -p "$work" && cp fuzz/corpus/$name/* "$work"/
  build-fuzz/fuzz_$name -seed="$seed" -runs="${runs[$name]}" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 \
    -max_len=65536 -print_final_stats=1 -artifact_prefix=build-fuzz/artifacts/$name- "$work" > build-fuzz/$name.log 2>&1
}
report() {
  local name=$1 rc=$2
  echo "fuzzing $name: ${runs[$name]} inputs from seed $seed, at most ${seconds} s"
  if [ "$rc" -ne 0 ]; then
    echo "fuzz_$name found a failure; its log is build-fuzz/$name.log, the input in build-fuzz/artifacts/:"
    tail -n 40 build-fuzz/$name.log
    return 1
  fi
  grep -E "stat::number_of_executed_units|stat::peak_rss_mb" build-fuzz/$name.log | tr '\n' ' '
  echo
}
status=0
for pair in "calibration_json log" "npy text_table"; do
  set -- $pair
  rc1=0 rc2=0
  fuzz_one "$1" & first=$!
  fuzz_one "$2" & second=$!
  wait $first || rc1=$?
  wait $second || rc2=$?
  report "$1" $rc1 || status=1
  report "$2" $rc2 || status=1
done
exit $status
