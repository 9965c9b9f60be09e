#!/usr/bin/env bash
# Issue 42 §1: Recognize against the same-payload ceiling, builds side by
# side. A memory of 1,000 views (16 robots teaching with 2 mm noise) is
# grown once; then, each round, each build's server starts on a copy of it
# and answers `objmem load` (16 robots, closed loop) with Recognize, then
# with the same Recognize refused after parsing (--top-k 0). Per
# measurement: the answered rate and the CPU per call of the server (from
# /proc) and of the load generator (both on this machine's cores), which
# move less between minutes than the rates do. Loopback only.
# Usage: tests/benchmarks/ceiling_before_after.sh BUILD... (ROUNDS=5 SECS=10)
set -euo pipefail
rounds=${ROUNDS:-5}
seconds=${SECS:-10}
dataset=${OBJMEM_DATASET:-$(cd "$(dirname "$0")/../.." && pwd)/../shared/datasets/restaurant}
objmem=$1/client/objmem
work=$(mktemp -d)
source "$(dirname "$0")/objmem_servers.sh"
trap 'objmem_stop_all; rm -rf "$work"' EXIT
tick=$(getconf CLK_TCK)

objmem_start "$1/server/objmem-server" "$work/grow.log" --data-dir "$work/memory"
"$objmem" load --server "$OBJMEM_ADDRESS" --robots 16 --duration 86400 \
  --requests 1000 --mix teach=1 --noise 0.002 --dataset "$dataset" \
  --json >/dev/null 2>&1
objmem_stop

server_ticks() { awk '{print $14 + $15}' "/proc/$OBJMEM_PID/stat"; }
measure() {  # [load flags]: "N/s server X us client Y us"
  local before after client
  before=$(server_ticks)
  /usr/bin/time -f '%U %S' -o "$work/time" "$objmem" load --server "$OBJMEM_ADDRESS" \
    --robots 16 --duration "$seconds" --mix recognize=1 --dataset "$dataset" \
    --json "$@" >"$work/load.json" 2>/dev/null
  client=$(awk '{print $1 + $2}' "$work/time")
  after=$(server_ticks)
  python3 - "$work/load.json" "$before" "$after" "$client" "$tick" <<'PY'
import json, sys
load = json.load(open(sys.argv[1]))
before, after, client, tick = map(float, sys.argv[2:])
calls = load["requests"]
print(f"{load['answered_per_s']:.0f}/s server {1e6 * (after - before) / tick / calls:.1f} us"
      f" client {1e6 * client / calls:.1f} us")
PY
}

for round in $(seq "$rounds"); do
  for build in "$@"; do
    rm -rf "$work/copy" && cp -a "$work/memory" "$work/copy"
    objmem_start "$build/server/objmem-server" "$work/server.log" \
      --data-dir "$work/copy" --log-level warn
    "$objmem" info --server "$OBJMEM_ADDRESS" --timeout 60 >/dev/null
    answered=$(measure)
    refused=$(measure --top-k 0)
    objmem_stop
    echo "round $round $build recognize $answered | refused $refused"
  done
done
