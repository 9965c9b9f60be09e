#!/usr/bin/env bash
# Measures two builds of objmem side by side, interleaved, so that a change
# on a hot path shows before and after in one run on the same noisy machine:
# recognition_benchmark (GOOD-15, Manhattan, 1-NN), search_benchmark
# (objmem's search, 1k and 100k, single and batch of 64), the
# 1,000-instance closed-loop `objmem load` (Recognize, 8 robots, 10 s),
# durable Teach (8 robots, 10 s, SQLite) and, with OBJMEM_PROPAGATION=1,
# replication propagation through PostgreSQL (replica_benchmark: a Teach
# acknowledged on one replica until another answers it, quiet and beside 8
# teaching robots). OBJMEM_SERVER_ONLY=1 leaves out the two in-process
# benchmarks (for a change that touches the server only).
# Usage: tests/benchmarks/before_after.sh BEFORE_BUILD AFTER_BUILD [ROUNDS]
#   (BUILD: a build folder of either tree, e.g. a git worktree's build/)
set -euo pipefail
before=$1
after=$2
rounds=${3:-2}
dataset=${OBJMEM_DATASET:-$(cd "$(dirname "$0")/../.." && pwd)/../shared/datasets/restaurant}
work=$(mktemp -d)
source "$(dirname "$0")/objmem_servers.sh"
trap 'objmem_stop_all; rm -rf "$work"' EXIT
"$(dirname "$0")/dataset_subset.sh" "$dataset" "$work/ds1000" 50

load() {  # BUILD LABEL MIX
  local build=$1 label=$2 mix=$3 data="$work/$2-$RANDOM"
  objmem_start "$build/server/objmem-server" "$data.log" --data-dir "$data" \
    --log-level warn
  local pid=$OBJMEM_PID
  local address=$OBJMEM_ADDRESS
  [ "$mix" = recognize ] &&
    "$build/client/objmem" import --server "$address" "$work/ds1000" >/dev/null 2>&1
  printf '%s %s: ' "$label" "$mix"
  "$build/client/objmem" load --server "$address" --robots 8 --duration 10 \
    --mix "$mix=1" --dataset "$dataset" --json 2>/dev/null |
    MIX=$mix python3 -c 'import json,os,sys; r=json.load(sys.stdin); k=r.get("kinds",{}).get(os.environ["MIX"],r); print("throughput/s", round(r["throughput"]), "p50_ms", k.get("p50_ms"), "p99_ms", k.get("p99_ms"), "errors", r.get("errors"))' ||
    echo "(load output not understood)"
  objmem_stop "$pid"
}

for round in $(seq "$rounds"); do
  for side in before after; do
    build=${!side}
    echo "== round $round: $side ($build)"
    if [ "${OBJMEM_SERVER_ONLY:-0}" != 1 ]; then
      "$build/tests/benchmarks/recognition_benchmark" \
        --benchmark_filter='BM_Good15/|BM_Distance/0$|BM_Recognize/' \
        --benchmark_repetitions=5 --benchmark_report_aggregates_only=true 2>/dev/null |
        grep -E '_median' || true
      "$build/tests/benchmarks/search_benchmark" \
        --benchmark_filter='BM_Objmem/instances:(1000|100000)/' \
        --benchmark_repetitions=3 --benchmark_report_aggregates_only=true 2>/dev/null |
        grep -E '_median' || true
    fi
    load "$build" "$side" recognize
    load "$build" "$side" teach
    if [ "${OBJMEM_PROPAGATION:-0}" = 1 ]; then
      "$build/tests/benchmarks/replica_benchmark" 500 1000 | grep propagation ||
        true  # a before build's start-up stage may fail: propagation came first
    fi
  done
done
