#!/usr/bin/env bash
# Issue 25 §3 and §4 through the server, on loopback only: one default
# server (SQLite) whose memory grows to each of SIZES (16 robots teaching
# the dataset's views with 2 mm noise, so every view is distinct); at each
# size, two rounds of the empty call (health Check), Recognize, and the
# same Recognize refused right after parsing (--top-k 0: the transport's
# ceiling for requests that carry a cloud; answered_per_s), each with 16
# robots for SECONDS_EACH; the server's RSS. Then the server is stopped
# (SIGTERM) and started again on the largest memory: the time to SERVING,
# RSS and Recognize once more. One JSON line of the load generator per
# measurement, into DIR/served.log.
# Usage: tests/benchmarks/served_search_benchmarks.sh [DATASET] [DIR]
#   SIZES="1000 200000 1000000" SECONDS_EACH=15
set -euo pipefail
cd "$(dirname "$0")/../.."
dataset=$(realpath "${1:-../shared/datasets/restaurant}")
out=$(realpath -m "${2:-/tmp/objmem-served}")
sizes=${SIZES:-"1000 200000 1000000"}
seconds=${SECONDS_EACH:-15}
objmem=./build/client/objmem
server=./build/server/objmem-server
work=$(mktemp -d)
source tests/benchmarks/objmem_servers.sh
trap 'objmem_stop_all; rm -rf "$work"' EXIT
mkdir -p "$out"
log=$out/served.log
: >"$log"

start_server() {
  objmem_start "$server" "$out/server.log" --data-dir "$work/memory"
  address=$OBJMEM_ADDRESS
}
rss() { awk '/VmRSS/ {print $2 * 1024}' "/proc/$OBJMEM_PID/status"; }
load() {  # ROBOTS MIX [flags]: the generator's JSON line
  "$objmem" load --server "$address" --robots "$1" --duration "$seconds" \
    --mix "$2" --dataset "$dataset" --json "${@:3}" 2>/dev/null
}

start_server
"$objmem" info --server "$address" >/dev/null
taught=0
for size in $sizes; do
  echo "size $size teach $("$objmem" load --server "$address" --robots 16 \
    --duration 86400 --requests $((size - taught)) --mix teach=1 \
    --noise 0.002 --dataset "$dataset" --json 2>/dev/null)" | tee -a "$log"
  taught=$size
  for round in 1 2; do
    echo "size $size round $round empty $(load 16 health=1)" | tee -a "$log"
    echo "size $size round $round recognize $(load 16 recognize=1)" | tee -a "$log"
    echo "size $size round $round refused $(load 16 recognize=1 --top-k 0)" | tee -a "$log"
  done
  echo "size $size rss $(rss)" | tee -a "$log"
done
objmem_stop
began=$(date +%s.%N)
start_server
"$objmem" info --server "$address" --timeout 600 >/dev/null
echo "restart $taught serving_s $(echo "$(date +%s.%N) - $began" | bc) rss $(rss)" | tee -a "$log"
echo "restart $taught recognize $(load 16 recognize=1)" | tee -a "$log"
objmem_stop
