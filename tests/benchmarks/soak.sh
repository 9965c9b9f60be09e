#!/usr/bin/env bash
# Issue 6 §8 and issue 23 §4: a soak, of one server or of a fleet memory.
#   --replicas 1 (the default): one objmem-server on its embedded SQLite;
#   --replicas N (N >= 2): deploy/cluster.sh's PostgreSQL and N replicas
#       sharing it (a fresh ./cluster), the robots spread over them.
# 1,000 instances are taught first; then one load of MINUTES (default 10)
# from 16 robots of recognize=8,teach=1,correct=1,delete=3 (each robot
# deletes the oldest instance it stored, more often than it adds one, so
# the memory keeps its size), at RATE requests/s (default: half the
# closed-loop maximum of the same mix, measured for 10 s first). Every
# SAMPLE seconds (default 10) it samples the memory's size and each
# server's RSS and open file descriptors; at the end it writes, per sample,
# the requests, errors and p99 since the last one (from the load's
# per-request CSV) beside them, to DIR/soak.csv (replicas 1) or
# DIR/cluster_soak.csv. Passes when no call failed and, after the first
# minute, the memory kept its size (the end within 5 %), no server's RSS
# grew by more than 5 % and no server's descriptors grew.
# Usage: tests/benchmarks/soak.sh [--replicas N] [DATASET] [DIR]
#        MINUTES=10 RATE=... SAMPLE=10
set -euo pipefail
cd "$(dirname "$0")/../.."
replicas=1
if [ "${1:-}" = --replicas ]; then
  replicas=$2
  shift 2
fi
[[ "$replicas" =~ ^[1-9][0-9]*$ ]] || { echo "soak.sh: --replicas must be >= 1" >&2; exit 2; }
dataset=$(realpath "${1:-../shared/datasets/restaurant}")
out=$(realpath -m "${2:-docs/figures}")
minutes=${MINUTES:-10}
sample_seconds=${SAMPLE:-10}
objmem=./build/client/objmem
work=$(mktemp -d)
sampler=
source tests/benchmarks/objmem_servers.sh
cleanup() {
  [ -z "$sampler" ] || kill "$sampler" 2>/dev/null || true
  objmem_stop_all
  if [ "$replicas" -gt 1 ]; then
    bash deploy/cluster.sh stop >/dev/null 2>&1 || true
    rm -rf cluster
  fi
  rm -rf "$work"
}
trap cleanup EXIT
mkdir -p "$out"
if [ "$replicas" -eq 1 ]; then
  objmem_start ./build/server/objmem-server "$work/server.log" \
    --data-dir "$work/memory"
  pids=("$OBJMEM_PID")
  target=$OBJMEM_ADDRESS
  first=$OBJMEM_ADDRESS
  csv="$out/soak.csv"
else
  [ ! -e cluster ] || { echo "./cluster exists: deploy/cluster.sh stop and remove it first" >&2; exit 1; }
  target=$(bash deploy/cluster.sh start "$replicas" | tail -1)
  mapfile -t pids <cluster/replicas.pid
  first=${target#ipv4:}
  first=${first%%,*}  # one replica, for the memory's size
  csv="$out/cluster_soak.csv"
fi
mix=recognize=8,teach=1,correct=1,delete=3
"$objmem" load --server "$target" --robots 16 --duration 60 --requests 1000 \
  --mix teach=1 --noise 0.002 --dataset "$dataset" --json >/dev/null 2>&1
field() { /usr/bin/python3 -c 'import json,sys; print(json.loads(sys.argv[1])[sys.argv[2]])' "$1" "$2"; }
if [ -n "${RATE:-}" ]; then
  rate=$RATE
else
  maximum=$(field "$("$objmem" load --server "$target" --robots 16 --duration 10 \
    --mix $mix --dataset "$dataset" --json 2>/dev/null)" throughput)
  rate=$(/usr/bin/python3 -c "print(int($maximum / 2))")
  echo "closed-loop maximum $maximum/s"
fi
echo "soaking $replicas server(s) at $rate/s for $minutes min"
sample() {  # seconds: the memory's size, each server's RSS and descriptors
  local row
  row="$1,$(field "$("$objmem" info --server "$first" --json)" instance_count)"
  for pid in "${pids[@]}"; do
    row+=",$(( $(awk '/VmRSS/ {print $2}' "/proc/$pid/status") * 1024 ))"
    row+=",$(ls "/proc/$pid/fd" | wc -l)"
  done
  echo "$row" >>"$work/samples.csv"
}
sample 0  # the start: the 1,000 instances taught
start=$(date +%s)
(for ((t = sample_seconds; t <= minutes * 60; t += sample_seconds)); do
   sleep $(( start + t - $(date +%s) ))
   sample "$t"
 done) &
sampler=$!
"$objmem" load --server "$target" --robots 16 --rate "$rate" \
  --duration $((minutes * 60)) --mix $mix --noise 0.002 --dataset "$dataset" \
  --csv "$work/requests.csv" --json >"$work/load.json" 2>/dev/null
wait "$sampler"
sampler=
/usr/bin/python3 - "$work" "$csv" "${#pids[@]}" <<'PY'
import csv, json, math, sys
work, path, servers = sys.argv[1], sys.argv[2], int(sys.argv[3])
samples = [list(map(int, line.split(","))) for line in open(work + "/samples.csv")]
times = [s[0] for s in samples]
latencies = [[] for _ in samples]
errors = [0] * len(samples)
for r in csv.DictReader(open(work + "/requests.csv")):
    started = float(r["start_s"])
    k = next((i for i, t in enumerate(times) if i > 0 and started < t), len(times) - 1)
    if r["code"] == "0":
        latencies[k].append(float(r["latency_ms"]))
    else:
        errors[k] += 1
def p99(values):
    values = sorted(values)
    return values[min(len(values) - 1, math.ceil(0.99 * len(values)) - 1)] if values else 0
columns = ["seconds", "requests", "errors", "p99_ms", "instances"]
for i in range(servers):
    columns += ["rss_bytes_%d" % i, "fds_%d" % i]
with open(path, "w") as f:
    f.write(",".join(columns) + "\n")
    for k, s in enumerate(samples):
        row = [s[0], len(latencies[k]) + errors[k], errors[k], "%.2f" % p99(latencies[k])] + s[1:]
        f.write(",".join(map(str, row)) + "\n")
load = json.load(open(work + "/load.json"))
per_sample = sorted(p99(l) for l in latencies[1:] if l)
print("%d s, %d requests, %d errors (%s), throughput %.0f/s; p99 per sample: "
      "median %.1f ms, worst %.1f ms; over the run p50 %.2f ms, p99 %.2f ms"
      % (times[-1], load["requests"], sum(errors), load["errors"],
         load["throughput"], per_sample[len(per_sample) // 2], per_sample[-1],
         load["p50_ms"], load["p99_ms"]))
ok = sum(errors) == 0 and not load["errors"]
warm = next(i for i, t in enumerate(times) if t >= 60)
size = [s[1] for s in samples]
drift = (size[-1] - size[warm]) / size[warm]
print("memory: %d instances at the start, %d after the first minute, %d at "
      "the end (%+.1f%%)" % (size[0], size[warm], size[-1], 100 * drift))
ok = ok and abs(drift) <= 0.05
for i in range(servers):
    rss = [s[2 + 2 * i] for s in samples]
    fds = [s[3 + 2 * i] for s in samples]
    growth = (rss[-1] - rss[warm]) / rss[warm]
    print("server %d: RSS %.1f MB at the start, %.1f MB after the first "
          "minute, %.1f MB at the end (%+.2f%%); descriptors %d -> %d"
          % (i, rss[0] / 1e6, rss[warm] / 1e6, rss[-1] / 1e6, 100 * growth,
             fds[warm], fds[-1]))
    ok = ok and growth <= 0.05 and fds[-1] <= fds[warm]
print("soak", "PASSED" if ok else "FAILED")
sys.exit(0 if ok else 1)
PY
