#!/usr/bin/env bash
# Builds the libFuzzer targets of tests/fuzz in the clang ASan + UBSan build
# of deploy/sanitize.sh asan (build-asan: coverage over all of objmem, one
# build for the sanitizer suite and the fuzzers) and runs them side by side
# for SECONDS each (default 60), starting from the committed seeds in
# tests/fuzz/corpus (left untouched: new inputs go to build-asan/corpus).
# A crash, leak, hang or sanitizer report fails the run and leaves its input
# in build-asan/artifacts. Expects the packages of deploy/install-deps.sh.
# Usage: deploy/fuzz.sh [SECONDS]
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${1:-60}
dir=build-asan
generator=()
[ -f "$dir/CMakeCache.txt" ] || generator=(-G Ninja)
CC=clang-14 CXX=clang++-14 cmake -S . -B "$dir" "${generator[@]}" \
  -DCMAKE_BUILD_TYPE=RelWithDebInfo -DOBJMEM_FUZZ=ON -DOBJMEM_BUILD_BENCHMARKS=OFF \
  "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=-O1 -gline-tables-only -DNDEBUG" \
  "-DCMAKE_C_FLAGS_RELWITHDEBINFO=-O1 -gline-tables-only -DNDEBUG"
cmake --build "$dir" --parallel "$(nproc)" --target request_fuzzer cloud_file_fuzzer http_request_fuzzer \
  scene_fuzzer tracking_fuzzer
mkdir -p "$dir/artifacts"
# A hostile input can ask a decoder for more memory than the machine has:
# in the real build that is a std::bad_alloc which the call turns into an
# error, so the fuzzer lets such an allocation fail (throw) rather than
# calling it a crash.
export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1:allocator_may_return_null=1
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
pids=()
fuzzers=(request_fuzzer cloud_file_fuzzer http_request_fuzzer scene_fuzzer
  tracking_fuzzer)
for fuzzer in "${fuzzers[@]}"; do
  mkdir -p "$dir/corpus/$fuzzer"
  "$dir/tests/fuzz/$fuzzer" "$dir/corpus/$fuzzer" "tests/fuzz/corpus/$fuzzer" \
    -max_total_time="$seconds" -timeout=10 -rss_limit_mb=4096 -malloc_limit_mb=2000000000 -max_len=65536 \
    -print_final_stats=1 -artifact_prefix="$dir/artifacts/$fuzzer-" \
    >"$dir/$fuzzer.log" 2>&1 &
  pids+=($!)
done
status=0
for i in "${!pids[@]}"; do
  fuzzer=${fuzzers[$i]}
  if wait "${pids[$i]}"; then
    echo "$fuzzer: no crash in ${seconds} s ($(grep -o 'stat::number_of_executed_units: [0-9]*' "$dir/$fuzzer.log" | cut -d' ' -f2) runs)"
  else
    echo "$fuzzer: FAILED (see $dir/$fuzzer.log and $dir/artifacts)" >&2
    tail -40 "$dir/$fuzzer.log" >&2
    status=1
  fi
done
exit $status
