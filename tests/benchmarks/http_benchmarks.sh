#!/usr/bin/env bash
# Issue 12 §4: /v1/recognize over HTTP beside gRPC Recognize, in one run on
# loopback: a 1,000-instance memory, the same 1,600-point binary PCD view
# (fatmug_53.pcd), 8 concurrent clients, closed loop, ROUNDS alternating
# rounds of SECONDS each (wrk for HTTP, `objmem load` for gRPC).
# Usage: tests/benchmarks/http_benchmarks.sh [DATASET] [ROUNDS] [SECONDS]
# (defaults ../shared/datasets/restaurant, 3, 20). Needs a Release build in
# ./build and wrk (deploy/install-deps.sh).
set -euo pipefail
cd "$(dirname "$0")/../.."
dataset=$(realpath "${1:-../shared/datasets/restaurant}")
rounds=${2:-3}
seconds=${3:-20}
objmem=./build/client/objmem
server=./build/server/objmem-server
work=$(mktemp -d)
source tests/benchmarks/objmem_servers.sh
trap 'objmem_stop_all; rm -rf "$work"' EXIT

view="$dataset/fatmug/fatmug_53.pcd"
grep -qa '^POINTS 1600$' "$view"
mkdir -p "$work/one/fatmug"
cp "$view" "$work/one/fatmug/"
tests/benchmarks/dataset_subset.sh "$dataset" "$work/ds1000" 50

objmem_start "$server" "$work/server.log" --data-dir "$work/memory" \
  --http-listen 127.0.0.1:0
http_port=${OBJMEM_HTTP_ADDRESS##*:}
address=$OBJMEM_ADDRESS
"$objmem" info --server "$address" >/dev/null
"$objmem" import --server "$address" "$work/ds1000" 2>/dev/null
echo "memory: $("$objmem" info --server "$address" --json | python3 -c 'import json,sys; print(json.load(sys.stdin)["instance_count"])') instances"

for round in $(seq "$rounds"); do
  echo "== round $round: gRPC Recognize, 8 robots, ${seconds} s"
  "$objmem" load --server "$address" --robots 8 --duration "$seconds" \
    --mix recognize=1 --dataset "$work/one" --json 2>/dev/null
  echo
  echo "== round $round: HTTP POST /v1/recognize, 8 connections, ${seconds} s"
  OBJMEM_BODY="$view" wrk -t 2 -c 8 -d "${seconds}s" --latency \
    -s tests/benchmarks/http_recognize.lua "http://127.0.0.1:$http_port"
done
