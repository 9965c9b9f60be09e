#!/usr/bin/env bash
# Where a request's cloud is described, before and after, side by side: a
# server whose memory uses ESF (16-70 ms a view) answers Recognize from 8
# robots while the same robots send health checks (a call that needs no
# work): with ESF described on gRPC's callback threads, those threads are
# busy and the health checks wait behind them; described on the service's
# own executor, they are answered at once. Loopback only.
# Usage: tests/benchmarks/describe_threads.sh BEFORE_BUILD AFTER_BUILD [ROUNDS]
set -euo pipefail
before=$1
after=$2
rounds=${3:-2}
dataset=${OBJMEM_DATASET:-$(cd "$(dirname "$0")/../.." && pwd)/../shared/datasets/restaurant}
work=$(mktemp -d)
source "$(dirname "$0")/objmem_servers.sh"
trap 'objmem_stop_all; rm -rf "$work"' EXIT
"$(dirname "$0")/dataset_subset.sh" "$dataset" "$work/ds200" 10

run() {  # BUILD LABEL
  local build=$1 label=$2 data="$work/$2-$RANDOM"
  objmem_start "$build/server/objmem-server" "$data.log" --data-dir "$data" \
    --descriptor esf --color-space none --color-weight 0 --log-level warn
  local pid=$OBJMEM_PID
  local address=$OBJMEM_ADDRESS
  "$build/client/objmem" import --server "$address" "$work/ds200" >/dev/null 2>&1
  printf '%s: ' "$label"
  "$build/client/objmem" load --server "$address" --robots 8 --duration 10 \
    --mix recognize=1,health=1 --dataset "$dataset" --csv "$data.csv" \
    >/dev/null 2>&1
  python3 - "$data.csv" <<'PY'
import csv, sys
rows = list(csv.DictReader(open(sys.argv[1])))
def line(kind):
    ms = sorted(float(r["latency_ms"]) for r in rows if r["kind"] == kind and r["code"] == "0")
    errors = sum(1 for r in rows if r["kind"] == kind and r["code"] != "0")
    pick = lambda q: ms[min(len(ms) - 1, int(q * len(ms)))] if ms else float("nan")
    return "%s %d ok, p50 %.2f ms, p99 %.2f ms, %d errors" % (kind, len(ms), pick(0.5), pick(0.99), errors)
print(line("recognize"), "|", line("health"))
PY
  objmem_stop "$pid"
}

for round in $(seq "$rounds"); do
  for side in before after; do
    run "${!side}" "round $round $side"
  done
done
