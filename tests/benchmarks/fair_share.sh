#!/usr/bin/env bash
# Issue 45 §2: two polite robots (40 Recognize/s each, open loop) alone and
# beside one robot's 64-way flood, on a memory of 1,000 views. The flood
# runs from a load generator of its own at nice 19, standing in for a
# flood whose client is on another machine: the polite robots' client then
# waits for no core behind the flood's 64 threads, and what is left of the
# polite robots' tail is the server's. Loopback only.
# Usage: tests/benchmarks/fair_share.sh BUILD [SERVER FLAGS...] (ROUNDS=2 SECS=10)
set -euo pipefail
build=$1
shift
rounds=${ROUNDS:-2}
seconds=${SECS:-10}
dataset=${OBJMEM_DATASET:-$(cd "$(dirname "$0")/../.." && pwd)/../shared/datasets/restaurant}
objmem=$build/client/objmem
work=$(mktemp -d)
source "$(dirname "$0")/objmem_servers.sh"
trap 'objmem_stop_all; rm -rf "$work"' EXIT
objmem_start "$build/server/objmem-server" "$work/server.log" \
  --data-dir "$work/memory" --log-level warn "$@"
"$objmem" load --server "$OBJMEM_ADDRESS" --robots 16 --duration 86400 \
  --requests 1000 --mix teach=1 --noise 0.002 --dataset "$dataset" \
  --json >/dev/null 2>&1
polite() {
  "$objmem" load --server "$OBJMEM_ADDRESS" --robots 2 --rate 80 \
    --duration "$seconds" --mix recognize=1 --dataset "$dataset" --json \
    2>/dev/null |
    python3 -c 'import json,sys; d=json.load(sys.stdin); print("p50 %.2f ms p99 %.2f ms" % (d["p50_ms"], d["p99_ms"]))'
}
for round in $(seq "$rounds"); do
  echo "round $round polite alone: $(polite)"
  nice -n 19 "$objmem" load --server "$OBJMEM_ADDRESS" --robots 1 --rate 1 \
    --flood 64 --duration $((seconds + 4)) --mix recognize=1 \
    --dataset "$dataset" --json >"$work/flood.json" 2>/dev/null &
  flood=$!
  sleep 2
  echo "round $round polite beside the flood: $(polite)"
  wait "$flood"
  echo "round $round the flood: $(python3 -c 'import json,sys; print(round(json.load(open(sys.argv[1]))["flood"]["answered_per_s"]))' "$work/flood.json")/s"
done
