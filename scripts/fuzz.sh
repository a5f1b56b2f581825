#!/usr/bin/env bash
# Builds the libFuzzer targets of fuzz/ with clang-14 (AddressSanitizer + UBSan, in
# build-asan/, the sanitizer build of scripts/test.sh) and runs each for a bounded time on
# its committed corpus fuzz/corpus/NAME, with the dictionary fuzz/NAME.dict.
# Usage: scripts/fuzz.sh [SECONDS per target, default 60] [NAME...]
#        scripts/fuzz.sh build   (only configure build-asan/; scripts/test.sh then builds it all)
#   NAME: scenario, time_series, policy, chain_options (default: all)
# New inputs go to build-asan/corpus/NAME; FUZZ_MERGE=1 then merges them, minimised, into
# fuzz/corpus/NAME, keeping only inputs that reach a branch it does not (-use_counters=0: a
# new hit count of a branch already reached is not new coverage; this keeps it small). A crash, a sanitizer
# report, a leak, an input slower than 10 s (FUZZ_TIMEOUT) or above 2 GB RSS fails the run; the
# input is saved as build-asan/crash-* (or timeout-*, oom-*) and the log's tail printed. Long runs
# at a low priority beside other work (nice -n 19) need a larger FUZZ_TIMEOUT: a starved process
# can wait longer than 10 s for the CPU within one input.
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${1:-60}
[ $# -gt 0 ] && shift
targets=("$@")
[ ${#targets[@]} -gt 0 ] || targets=(scenario time_series policy chain_options)
build=build-asan
symbolizer=external_symbolizer_path=/usr/lib/llvm-14/bin/llvm-symbolizer  # reports with file:line

CC=clang-14 CXX=clang++-14 cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=Release -DSMG_SANITIZE=ON -DSMG_BUILD_TESTS=ON \
  -DSMG_BUILD_FUZZERS=ON -DSMG_BUILD_BENCH=OFF -DSMG_BUILD_PYTHON=OFF \
  -DSMG_MPI=OFF >/dev/null  # the build without MPI, tested here (Open MPI's own allocations would be leaks to LSan)
[ "$seconds" = build ] && exit 0
cmake --build "$build" -j "$(nproc)" --target "${targets[@]/#/fuzz_}"

for name in "${targets[@]}"; do
  work=$build/corpus/$name
  log=$build/fuzz_$name.log
  mkdir -p "$work"
  if ! ASAN_OPTIONS=$symbolizer UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1:$symbolizer "$build/fuzz_$name" -max_total_time="$seconds" \
      -timeout="${FUZZ_TIMEOUT:-10}" -rss_limit_mb=2048 -max_len=65536 -print_final_stats=1 -artifact_prefix=$build/ \
      -dict="fuzz/$name.dict" "$work" "fuzz/corpus/$name" >"$log" 2>&1; then
    tail -n 60 "$log"
    echo "fuzz.sh: fuzz_$name FAILED; the input is in $build/ (see $log)" >&2
    exit 1
  fi
  runs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log")
  rate=$(sed -n 's/^stat::average_exec_per_sec: *//p' "$log")
  added=$(sed -n 's/^stat::new_units_added: *//p' "$log")
  corpus=$(grep -o 'corp: [0-9]*/[0-9]*[a-zA-Z]*' "$log" | tail -n 1)
  echo "fuzz.sh: fuzz_$name: $runs inputs in ${seconds} s ($rate exec/s), $added new, $corpus"
  if [ "${FUZZ_MERGE:-0}" = 1 ]; then
    "$build/fuzz_$name" -merge=1 -use_counters=0 -max_len=65536 "fuzz/corpus/$name" "$work" >>"$log" 2>&1
    echo "fuzz.sh: fuzz/corpus/$name: $(ls "fuzz/corpus/$name" | wc -l) files, $(cat "fuzz/corpus/$name"/* | wc -c) bytes"
  fi
done
