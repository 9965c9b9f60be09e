#!/usr/bin/env bash
# Issue 6 §8: a soak. One server with 1,000 instances; the generator's
# closed-loop maximum for the mix recognize=8,teach=1,correct=1,delete=3
# with 16 robots (10 s; each robot deletes the oldest instance it stored,
# more often than it adds one, so the memory keeps its size); then MINUTES
# (default 10) at half that rate, sampling the server's RSS, open file
# descriptors and instance count every 10 s into DIR/soak.csv. Passes when
# no call failed and, after the first minute, RSS grew by at most 5% and
# the descriptors not at all.
# Usage: tests/benchmarks/soak.sh [DATASET] [DIR]   MINUTES=10
set -euo pipefail
cd "$(dirname "$0")/../.."
dataset=$(realpath "${1:-../shared/datasets/restaurant}")
out=$(realpath -m "${2:-docs/figures}")
minutes=${MINUTES:-10}
objmem=./build/client/objmem
work=$(mktemp -d)
source tests/benchmarks/objmem_servers.sh
trap 'objmem_stop_all; rm -rf "$work"' EXIT
mkdir -p "$out"
objmem_start ./build/server/objmem-server "$work/server.log" \
  --data-dir "$work/memory"
pid=$OBJMEM_PID
address=$OBJMEM_ADDRESS
"$objmem" info --server "$address" >/dev/null
"$objmem" load --server "$address" --robots 16 --duration 60 --requests 1000 \
  --mix teach=1 --noise 0.002 --dataset "$dataset" --json >/dev/null 2>&1
field() { /usr/bin/python3 -c 'import json,sys; print(json.loads(sys.argv[1])[sys.argv[2]])' "$1" "$2"; }
mix=recognize=8,teach=1,correct=1,delete=3
maximum=$(field "$("$objmem" load --server "$address" --robots 16 --duration 10 \
  --mix $mix --dataset "$dataset" --json 2>/dev/null)" throughput)
rate=$(/usr/bin/python3 -c "print(int($maximum / 2))")
echo "closed-loop maximum $maximum/s; soaking at $rate/s for $minutes min"
"$objmem" load --server "$address" --robots 16 --rate "$rate" \
  --duration $((minutes * 60)) --mix $mix --noise 0.002 --dataset "$dataset" \
  --json >"$work/soak.json" 2>/dev/null &
loader=$!
echo "seconds,rss_bytes,fds,instances" >"$out/soak.csv"
for ((t = 0; t <= minutes * 60; t += 10)); do
  rss=$(( $(awk '/VmRSS/ {print $2}' /proc/$pid/status) * 1024 ))
  fds=$(ls /proc/$pid/fd | wc -l)
  instances=$(field "$("$objmem" info --server "$address" --json)" instance_count)
  echo "$t,$rss,$fds,$instances" | tee -a "$out/soak.csv"
  sleep 10
done
wait $loader
cat "$work/soak.json"
/usr/bin/python3 - "$out/soak.csv" "$work/soak.json" <<'PY'
import csv, json, sys
rows = [{k: float(v) for k, v in r.items()} for r in csv.DictReader(open(sys.argv[1]))]
result = json.load(open(sys.argv[2]))
warm = next(r for r in rows if r["seconds"] >= 60)
last = rows[-1]
growth = (last["rss_bytes"] - warm["rss_bytes"]) / warm["rss_bytes"]
print("requests %d, errors %s, throughput %.0f/s, p99 %.2f ms" % (
    result["requests"], result["errors"], result["throughput"], result["p99_ms"]))
print("after warm-up: RSS %.1f -> %.1f MB, instances %d -> %d, RSS growth "
      "%.2f%%, fds %d -> %d" % (
    warm["rss_bytes"] / 1e6, last["rss_bytes"] / 1e6, warm["instances"],
    last["instances"], 100 * growth, warm["fds"], last["fds"]))
ok = not result["errors"] and growth <= 0.05 and last["fds"] <= warm["fds"]
print("soak", "PASSED" if ok else "FAILED")
sys.exit(0 if ok else 1)
PY
