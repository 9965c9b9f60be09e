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
trap 'pkill -TERM -f "data-dir $work/" 2>/dev/null || true; rm -rf "$work"' EXIT
"$(dirname "$0")/dataset_subset.sh" "$dataset" "$work/ds1000" 50

start() {  # BUILD LABEL -> the server's address (its output to a file, so
           # that this command substitution does not wait for the server)
  local data="$work/$2"
  "$1/server/objmem-server" --listen 127.0.0.1:0 --port-file "$data.port" \
    --data-dir "$data" --log-level warn >"$data.log" 2>&1 &
  for _ in $(seq 100); do [ -s "$data.port" ] && break; sleep 0.1; done
  echo "127.0.0.1:$(cat "$data.port")"
}
declare -A addresses
addresses[before]=$(start "$before" before)
addresses[after]=$(start "$after" after)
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
