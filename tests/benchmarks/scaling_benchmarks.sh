#!/usr/bin/env bash
# Issue 5 §3 and §5 in one run, on loopback only: one server whose memory
# grows through SIZES (taught by 16 robots, 2 mm sensor noise so every view
# is distinct); at each size, the empty call (health Check) and Recognize
# with 16 robots, a lone robot's Recognize latency, RecognizeStream, RSS and
# database size; then throughput against the number of robots (1 → 64) at
# ROBOTS_AT instances. Writes DIR/sizes.csv and DIR/robots.csv and plots
# them (docs/figures by default).
# Usage: tests/benchmarks/scaling_benchmarks.sh [DATASET] [DIR]
#   SIZES="1000 10000 100000 1000000" ROBOTS_AT=10000 SECONDS_EACH=10
set -euo pipefail
cd "$(dirname "$0")/../.."
dataset=$(realpath "${1:-../shared/datasets/restaurant}")
out=$(realpath -m "${2:-docs/figures}")
sizes=${SIZES:-"1000 10000 100000 1000000"}
robots_at=${ROBOTS_AT:-10000}
seconds=${SECONDS_EACH:-10}
objmem=./build/client/objmem
server=./build/server/objmem-server
work=$(mktemp -d)
source tests/benchmarks/objmem_servers.sh
trap 'objmem_stop_all; rm -rf "$work"' EXIT
mkdir -p "$out"

objmem_start "$server" "$work/server.log" --data-dir "$work/memory"
pid=$OBJMEM_PID
address=$OBJMEM_ADDRESS
"$objmem" info --server "$address" >/dev/null

load() {  # ROBOTS MIX [extra flags] -> the generator's JSON line
  local robots=$1 mix=$2
  shift 2
  "$objmem" load --server "$address" --robots "$robots" --duration "$seconds" \
    --mix "$mix" --dataset "$dataset" --json "$@" 2>/dev/null
}
field() {  # JSON FIELD
  /usr/bin/python3 -c 'import json,sys; print(json.loads(sys.argv[1])[sys.argv[2]])' "$1" "$2"
}
rss_bytes() { echo $(( $(awk '/VmRSS/ {print $2}' /proc/$pid/status) * 1024 )); }

echo "instances,empty_per_s,recognize_per_s,recognize_p50_ms,recognize_p99_ms,lone_p50_ms,lone_p99_ms,stream_per_s,rss_bytes,descriptor_bytes,database_bytes" \
  >"$out/sizes.csv"
echo "instances,robots,empty_per_s,recognize_per_s,recognize_p50_ms,recognize_p99_ms" \
  >"$out/robots.csv"

taught=0
robots_curve() {
  for robots in 1 2 4 8 16 32 64; do
    empty=$(load "$robots" health=1)
    recognize=$(load "$robots" recognize=1)
    echo "$taught,$robots,$(field "$empty" throughput),$(field "$recognize" throughput),$(field "$recognize" p50_ms),$(field "$recognize" p99_ms)" \
      | tee -a "$out/robots.csv"
  done
}

for size in $sizes; do
  echo "== teaching up to $size instances"
  "$objmem" load --server "$address" --robots 16 --duration 86400 \
    --requests $((size - taught)) --mix teach=1 --noise 0.002 \
    --dataset "$dataset" --json 2>/dev/null
  taught=$size
  empty=$(load 16 health=1)
  recognize=$(load 16 recognize=1)
  lone=$(load 1 recognize=1)
  stream=$(load 16 stream=1)
  # GOOD-15 (675 values) and the colour (3), as float32: the raw descriptors.
  descriptor_bytes=$((size * 678 * 4))
  database_bytes=$(du -sb "$work/memory" | cut -f1)
  echo "$size,$(field "$empty" throughput),$(field "$recognize" throughput),$(field "$recognize" p50_ms),$(field "$recognize" p99_ms),$(field "$lone" p50_ms),$(field "$lone" p99_ms),$(field "$stream" throughput),$(rss_bytes),$descriptor_bytes,$database_bytes" \
    | tee -a "$out/sizes.csv"
  if [ "$size" = "$robots_at" ]; then robots_curve; fi
done
/usr/bin/python3 tests/benchmarks/plot_scaling.py "$out"
