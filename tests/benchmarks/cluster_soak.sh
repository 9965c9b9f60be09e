#!/usr/bin/env bash
# Issue 23 §4: a soak of a fleet memory. deploy/cluster.sh's PostgreSQL and
# three replicas (a fresh ./cluster), 1,000 instances taught first, then
# MINUTES (default 60) of a steady mixed load from 16 robots spread over the
# replicas: recognize=8,teach=1,correct=1,delete=3 at RATE requests/s
# (default 300; each robot deletes the oldest instance it stored, more often
# than it adds one, so the memory keeps its size), one generator run a
# minute. Writes each minute's requests, errors and p99, and every replica's
# RSS, to DIR/cluster_soak.csv. Passes when no call failed and no replica's
# RSS grew by more than 5% after the first minute.
# Usage: tests/benchmarks/cluster_soak.sh [DATASET] [DIR]   MINUTES=60 RATE=300
set -euo pipefail
cd "$(dirname "$0")/../.."
dataset=$(realpath "${1:-../shared/datasets/restaurant}")
out=$(realpath -m "${2:-docs/figures}")
minutes=${MINUTES:-60}
rate=${RATE:-300}
objmem=./build/client/objmem
[ ! -e cluster ] || { echo "./cluster exists: deploy/cluster.sh stop and remove it first" >&2; exit 1; }
trap 'bash deploy/cluster.sh stop > /dev/null 2>&1 || true; rm -rf cluster' EXIT
mkdir -p "$out"
target=$(bash deploy/cluster.sh start 3 | tail -1)
mapfile -t pids < cluster/replicas.pid
"$objmem" load --server "$target" --robots 16 --duration 60 --requests 1000 \
  --mix teach=1 --noise 0.002 --dataset "$dataset" --json > /dev/null 2>&1
field() { /usr/bin/python3 -c 'import json,sys; print(json.loads(sys.argv[1])[sys.argv[2]])' "$1" "$2"; }
rss() { echo $(( $(awk '/VmRSS/ {print $2}' "/proc/$1/status") * 1024 )); }
header="minute,requests,errors,p99_ms"
for i in "${!pids[@]}"; do header+=",rss_bytes_$i"; done
echo "$header" | tee "$out/cluster_soak.csv"
row="0,0,0,0"  # the start: the 1,000 instances taught
for pid in "${pids[@]}"; do row+=",$(rss "$pid")"; done
echo "$row" | tee -a "$out/cluster_soak.csv"
for ((minute = 1; minute <= minutes; minute++)); do
  result=$("$objmem" load --server "$target" --robots 16 --rate "$rate" \
    --duration 60 --mix recognize=8,teach=1,correct=1,delete=3 --noise 0.002 \
    --dataset "$dataset" --json 2> /dev/null)
  errors=$(/usr/bin/python3 -c 'import json,sys; print(sum(json.loads(sys.argv[1])["errors"].values()))' "$result")
  row="$minute,$(field "$result" requests),$errors,$(field "$result" p99_ms)"
  for pid in "${pids[@]}"; do row+=",$(rss "$pid")"; done
  echo "$row" | tee -a "$out/cluster_soak.csv"
done
/usr/bin/python3 - "$out/cluster_soak.csv" <<'PY'
import csv, sys
start, *rows = list(csv.DictReader(open(sys.argv[1])))
replicas = [k for k in start if k.startswith("rss_bytes_")]
errors = sum(int(r["errors"]) for r in rows)
requests = sum(int(r["requests"]) for r in rows)
p99 = sorted(float(r["p99_ms"]) for r in rows)
print("%d minutes, %d requests, %d errors; p99 per minute: median %.1f ms, "
      "worst %.1f ms" % (len(rows), requests, errors, p99[len(p99) // 2], p99[-1]))
ok = errors == 0
for k in replicas:
    begin, first, last = float(start[k]), float(rows[0][k]), float(rows[-1][k])
    growth = (last - first) / first
    print("replica %s: RSS %.1f MB at the start, %.1f MB after minute 1, "
          "%.1f MB at the end (%+.2f%% after minute 1)"
          % (k[-1], begin / 1e6, first / 1e6, last / 1e6, 100 * growth))
    ok = ok and growth <= 0.05
print("cluster soak", "PASSED" if ok else "FAILED")
sys.exit(0 if ok else 1)
PY
