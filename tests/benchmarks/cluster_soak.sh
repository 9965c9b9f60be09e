#!/usr/bin/env bash
# Issue 23 §4: a soak of a fleet memory. deploy/cluster.sh's PostgreSQL and
# three replicas (a fresh ./cluster), 1,000 instances taught first, then one
# load of MINUTES (default 60) at a steady mixed load from 16 robots spread
# over the replicas: recognize=8,teach=1,correct=1,delete=3 at RATE
# requests/s (default 300; each robot deletes the oldest instance it
# stored, more often than it adds one, so the memory keeps its size).
# Every minute it samples each replica's RSS and the memory's size; at the
# end it writes each minute's requests, errors and p99 (from the load's
# per-request CSV), the size and the RSS to DIR/cluster_soak.csv. Passes
# when no call failed, the memory kept its size (the end within 5% of
# minute 1) and no replica's RSS grew by more than 5% after minute 1.
# Usage: tests/benchmarks/cluster_soak.sh [DATASET] [DIR]   MINUTES=60 RATE=300
set -euo pipefail
cd "$(dirname "$0")/../.."
dataset=$(realpath "${1:-../shared/datasets/restaurant}")
out=$(realpath -m "${2:-docs/figures}")
minutes=${MINUTES:-60}
rate=${RATE:-300}
objmem=./build/client/objmem
[ ! -e cluster ] || { echo "./cluster exists: deploy/cluster.sh stop and remove it first" >&2; exit 1; }
work=$(mktemp -d)
sampler=
trap '[ -z "$sampler" ] || kill "$sampler" 2> /dev/null || true
      bash deploy/cluster.sh stop > /dev/null 2>&1 || true; rm -rf cluster "$work"' EXIT
mkdir -p "$out"
target=$(bash deploy/cluster.sh start 3 | tail -1)
mapfile -t pids < cluster/replicas.pid
first=${target#ipv4:}
first=${first%%,*}  # one replica, for the memory's size
"$objmem" load --server "$target" --robots 16 --duration 60 --requests 1000 \
  --mix teach=1 --noise 0.002 --dataset "$dataset" --json > /dev/null 2>&1
sample() {  # minute: the memory's size and every replica's RSS
  local row="$1,$("$objmem" info --server "$first" --json |
    /usr/bin/python3 -c 'import json,sys; print(json.load(sys.stdin)["instance_count"])')"
  for pid in "${pids[@]}"; do
    row+=",$(( $(awk '/VmRSS/ {print $2}' "/proc/$pid/status") * 1024 ))"
  done
  echo "$row" >> "$work/samples.csv"
}
sample 0  # the start: the 1,000 instances taught
start=$(date +%s)
(for ((minute = 1; minute <= minutes; minute++)); do
   sleep $(( start + 60 * minute - $(date +%s) ))
   sample "$minute"
 done) &
sampler=$!
"$objmem" load --server "$target" --robots 16 --rate "$rate" \
  --duration $(( 60 * minutes )) --mix recognize=8,teach=1,correct=1,delete=3 \
  --noise 0.002 --dataset "$dataset" --csv "$work/requests.csv" --json \
  > "$work/load.json" 2> /dev/null
wait "$sampler"
sampler=
/usr/bin/python3 - "$work" "$out/cluster_soak.csv" "${#pids[@]}" <<'PY'
import csv, json, math, sys
work, path, replicas = sys.argv[1], sys.argv[2], int(sys.argv[3])
samples = [list(map(int, line.split(","))) for line in open(work + "/samples.csv")]
minutes = len(samples) - 1
latencies = [[] for _ in range(minutes)]
errors = [0] * minutes
for r in csv.DictReader(open(work + "/requests.csv")):
    m = min(int(float(r["start_s"]) // 60), minutes - 1)
    if r["code"] == "0":
        latencies[m].append(float(r["latency_ms"]))
    else:
        errors[m] += 1
def p99(values):
    values = sorted(values)
    return values[min(len(values) - 1, math.ceil(0.99 * len(values)) - 1)] if values else 0
rss = ["rss_bytes_%d" % i for i in range(replicas)]
with open(path, "w") as f:
    f.write(",".join(["minute", "requests", "errors", "p99_ms", "instances"] + rss) + "\n")
    for m, s in enumerate(samples):
        done = m > 0
        row = [m, len(latencies[m - 1]) + errors[m - 1] if done else 0,
               errors[m - 1] if done else 0,
               "%.2f" % p99(latencies[m - 1]) if done else 0] + s[1:]
        f.write(",".join(map(str, row)) + "\n")
print(open(path).read(), end="")
load = json.load(open(work + "/load.json"))
per_minute = sorted(p99(l) for l in latencies)
print("%d minutes, %d requests, %d errors (%s); p99 per minute: median %.1f ms, "
      "worst %.1f ms; over the run p50 %.1f ms, p99 %.1f ms"
      % (minutes, load["requests"], sum(errors), load["errors"],
         per_minute[len(per_minute) // 2], per_minute[-1], load["p50_ms"],
         load["p99_ms"]))
ok = sum(errors) == 0
# The robots' last few instances come and go (16 robots, each a few
# instances behind its deletes): the size moves by a few percent from
# minute to minute; what must not happen is a trend.
size = [s[1] for s in samples]
drift = (size[-1] - size[1]) / size[1]
print("memory: %d instances at the start, %d after minute 1, %d at the end "
      "(%+.1f%%; %d to %d during the run)"
      % (size[0], size[1], size[-1], 100 * drift, min(size[1:]), max(size[1:])))
ok = ok and abs(drift) <= 0.05
for i in range(replicas):
    begin, first, last = samples[0][2 + i], samples[1][2 + i], samples[-1][2 + i]
    growth = (last - first) / first
    print("replica %d: RSS %.1f MB at the start, %.1f MB after minute 1, "
          "%.1f MB at the end (%+.2f%% after minute 1)"
          % (i, begin / 1e6, first / 1e6, last / 1e6, 100 * growth))
    ok = ok and growth <= 0.05
print("cluster soak", "PASSED" if ok else "FAILED")
sys.exit(0 if ok else 1)
PY
