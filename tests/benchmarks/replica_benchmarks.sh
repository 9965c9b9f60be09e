#!/usr/bin/env bash
# The replica figures of BENCHMARKS.md in one run, on loopback only, with
# deploy/cluster.sh (PostgreSQL 15 and 3 replicas):
#  1. durable Teach through 3 replicas, 16 robots closed loop, 3 x 10 s, and
#     through 1 replica for comparison;
#  2. Recognize at 1,000 instances, 16 robots closed loop, through 1, 2 and 3
#     replicas, 3 x 10 s each, interleaved;
#  3. propagation and start-up with 100,000 instances (replica_benchmark).
# Usage: tests/benchmarks/replica_benchmarks.sh [DATASET] (default
# ../shared/datasets/restaurant). Needs a Release build in ./build.
set -euo pipefail
cd "$(dirname "$0")/../.."
dataset=$(realpath "${1:-../shared/datasets/restaurant}")
objmem=./build/client/objmem
work=$(mktemp -d)
export OBJMEM_CLUSTER_PORT=56051
trap 'bash deploy/cluster.sh stop >/dev/null; rm -rf "$work" cluster' EXIT
rm -rf cluster
bash deploy/cluster.sh start 3 >/dev/null
one=127.0.0.1:56051
two=ipv4:127.0.0.1:56051,127.0.0.1:56052
three=ipv4:127.0.0.1:56051,127.0.0.1:56052,127.0.0.1:56053

load() {  # TARGET MIX [extra flags] -> throughput and p99
  "$objmem" load --server "$1" --robots 16 --mix "$2" --duration 10 \
    --dataset "$dataset" --json "${@:3}" 2>/dev/null |
    python3 -c 'import json,sys; d=json.load(sys.stdin); print("%.0f/s p50 %.1f ms p99 %.1f ms errors %s" % (d["throughput"], d["p50_ms"], d["p99_ms"], d["errors"]))'
}

echo "== durable Teach, 16 robots, closed loop, 10 s"
for round in 1 2 3; do
  echo "3 replicas: $(load "$three" teach=1 --noise 0.001)"
  echo "1 replica:  $(load "$one" teach=1 --noise 0.001)"
done
"$objmem" info --server "$three" --json | python3 -c 'import json,sys; d=json.load(sys.stdin); print("memory now", d["instance_count"], "instances")'

# A fresh memory of 1,000 views for Recognize.
bash deploy/cluster.sh stop >/dev/null
rm -rf cluster
bash deploy/cluster.sh start 3 >/dev/null
tests/benchmarks/dataset_subset.sh "$dataset" "$work/ds1000" 50
"$objmem" import --server "$three" "$work/ds1000" 2>/dev/null
echo "== Recognize, 1,000 instances, 16 robots, closed loop, 10 s"
for round in 1 2 3; do
  for target in "$one" "$two" "$three"; do
    echo "$(awk -F, '{print NF}' <<<"$target") replica(s): $(load "$target" recognize=1)"
  done
done

bash deploy/cluster.sh stop >/dev/null  # a quiet machine for the rest
echo "== propagation and start-up (build/tests/benchmarks/replica_benchmark)"
./build/tests/benchmarks/replica_benchmark 1000 100000
