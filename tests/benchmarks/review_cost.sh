#!/usr/bin/env bash
# What the review queue costs a Recognize: one objmem-server binary, its
# memory taught every other view of DATASET (per category), recognizing the
# views it was not taught (so that answers have doubts to measure and keep),
# three ways, ROUNDS rounds interleaved, `objmem load --robots 16 --duration
# SECONDS` each:
#   default  the review queue as it ships: 200 answers a second sampled
#            (5 neighbours searched, their doubt measured, the most useful
#            kept), the rest searching the caller's top_k
#   all      every answer sampled (--review-samples-per-second 1000000)
#   off      no queue (--review-capacity 0)
# Usage: tests/benchmarks/review_cost.sh BUILD DATASET [ROUNDS] [SECONDS]
set -euo pipefail
build=$(realpath "$1")
dataset=$(realpath "$2")
rounds=${3:-3}
seconds=${4:-15}
here=$(cd "$(dirname "$0")" && pwd)
source "$here/objmem_servers.sh"
work=$(mktemp -d)
trap 'objmem_stop_all; rm -rf "$work"' EXIT
# The taught half and the seen half, as symlinked folders.
for category in "$dataset"/*/; do
  name=$(basename "$category")
  mkdir -p "$work/taught/$name" "$work/seen/$name"
  i=0
  for view in "$category"*; do
    if [ $((i % 2)) -eq 0 ]; then
      ln -s "$view" "$work/taught/$name/"
    else
      ln -s "$view" "$work/seen/$name/"
    fi
    i=$((i + 1))
  done
done
objmem_start "$build/server/objmem-server" "$work/teach.log" --data-dir "$work/memory"
"$build/client/objmem" import --server "$OBJMEM_ADDRESS" "$work/taught" >/dev/null
objmem_stop
declare -A flags=([default]="" [all]="--review-samples-per-second 1000000"
  [off]="--review-capacity 0")
for arm in default all off; do cp -r "$work/memory" "$work/memory-$arm"; done
for round in $(seq "$rounds"); do
  for arm in default all off; do
    # shellcheck disable=SC2086
    objmem_start "$build/server/objmem-server" "$work/$arm.log" \
      --data-dir "$work/memory-$arm" ${flags[$arm]}
    rate=$("$build/client/objmem" load --server "$OBJMEM_ADDRESS" --robots 16 \
      --duration "$seconds" --dataset "$work/seen" --json 2>/dev/null |
      python3 -c 'import json,sys; r=json.load(sys.stdin); print(round(r["answered_per_s"]), round(r["p50_ms"], 3), round(r["p99_ms"], 3))')
    echo "round $round $arm: Recognize/s p50_ms p99_ms $rate"
    objmem_stop
  done
done
