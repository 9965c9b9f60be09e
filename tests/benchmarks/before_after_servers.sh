#!/usr/bin/env bash
# Recognize through two builds' servers, both up at once on the same
# 1,000-instance memory (the first 50 views of each category), the same
# `objmem load` (8 robots, closed loop) alternating between them: neither
# side gets a quieter minute of the host. Loopback only.
# Usage: tests/benchmarks/before_after_servers.sh BEFORE_BUILD AFTER_BUILD [ROUNDS] [SECONDS]
set -euo pipefail
before=$1
after=$2
rounds=${3:-6}
seconds=${4:-8}
dataset=${OBJMEM_DATASET:-$(cd "$(dirname "$0")/../.." && pwd)/../shared/datasets/restaurant}
work=$(mktemp -d)
source "$(dirname "$0")/objmem_servers.sh"
trap 'objmem_stop_all; rm -rf "$work"' EXIT
"$(dirname "$0")/dataset_subset.sh" "$dataset" "$work/ds1000" 50

declare -A addresses
for side in before after; do
  objmem_start "${!side}/server/objmem-server" "$work/$side.log" \
    --data-dir "$work/$side" --log-level warn
  addresses[$side]=$OBJMEM_ADDRESS
done
for side in before after; do
  "${!side}/client/objmem" import --server "${addresses[$side]}" "$work/ds1000" \
    >/dev/null 2>&1
done
for round in $(seq "$rounds"); do
  for side in before after; do
    printf 'round %s %-6s ' "$round" "$side"
    "$after/client/objmem" load --server "${addresses[$side]}" --robots 8 \
      --duration "$seconds" --mix recognize=1 --dataset "$dataset" --json \
      2>/dev/null |
      python3 -c 'import json,sys; r=json.load(sys.stdin); print("Recognize/s %d p50 %.2f ms p99 %.2f ms errors %s" % (r["throughput"], r["p50_ms"], r["p99_ms"], r["errors"]))'
  done
done
