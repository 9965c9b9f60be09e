#!/usr/bin/env bash
# The server figures of BENCHMARKS.md in one run, on loopback only:
#  1. Recognize against a 1,000-instance memory, 8 robots at 500 requests/s;
#  2. durable Teach throughput, 8 robots closed-loop;
#  3. start-up time with 10,000 stored instances (until `objmem info` answers).
# Usage: tests/benchmarks/server_benchmarks.sh [DATASET] (default
# ../shared/datasets/restaurant). Needs a Release build in ./build.
set -euo pipefail
cd "$(dirname "$0")/../.."
dataset=$(realpath "${1:-../shared/datasets/restaurant}")
objmem=./build/client/objmem
server=./build/server/objmem-server
work=$(mktemp -d)
source tests/benchmarks/objmem_servers.sh
trap 'objmem_stop_all; rm -rf "$work"' EXIT

# A 1,000-view subset: the first 50 views of each of the 20 categories.
tests/benchmarks/dataset_subset.sh "$dataset" "$work/ds1000" 50

objmem_start "$server" "$work/server.log" --data-dir "$work/memory1000"
address=$OBJMEM_ADDRESS
"$objmem" info --server "$address" >/dev/null
"$objmem" import --server "$address" "$work/ds1000" 2>/dev/null
echo "== Recognize, 1,000 instances, 8 robots, 500 requests/s, 20 s"
"$objmem" load --server "$address" --robots 8 --rate 500 --duration 20 \
  --mix recognize=1 --dataset "$dataset" --json 2>/dev/null
objmem_stop

objmem_start "$server" "$work/server.log" --data-dir "$work/teach"
address=$OBJMEM_ADDRESS
"$objmem" info --server "$address" >/dev/null
echo "== Durable Teach, 8 robots, closed loop, 20 s"
"$objmem" load --server "$address" --robots 8 --duration 20 --mix teach=1 \
  --dataset "$dataset" --json 2>/dev/null
objmem_stop

objmem_start "$server" "$work/server.log" --data-dir "$work/memory10000"
address=$OBJMEM_ADDRESS
"$objmem" info --server "$address" >/dev/null
"$objmem" load --server "$address" --robots 8 --duration 120 --requests 10000 \
  --mix teach=1 --dataset "$dataset" --json >/dev/null 2>&1
objmem_stop
echo "== Start-up with 10,000 stored instances (3 runs)"
for run in 1 2 3; do
  begin=$(date +%s.%N)
  objmem_start "$server" "$work/server.log" --data-dir "$work/memory10000"
  "$objmem" info --server "$OBJMEM_ADDRESS" --timeout 30 >/dev/null
  end=$(date +%s.%N)
  echo "ready after $(echo "$end - $begin" | bc) s"
  objmem_stop
done
