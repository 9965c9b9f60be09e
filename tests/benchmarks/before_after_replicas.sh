#!/usr/bin/env bash
# Durable Teach through two builds' replicas, both up at once on one
# PostgreSQL 15 (deploy/cluster.sh's, a fresh ./cluster): three replicas of
# each build on a database of its own, the same `objmem load` (16 robots,
# closed loop, teach only) alternating between them for ROUNDS rounds of
# SECONDS: neither side gets a quieter minute of the host. Loopback only.
# Usage: tests/benchmarks/before_after_replicas.sh BEFORE_BUILD AFTER_BUILD [ROUNDS] [SECONDS]
set -euo pipefail
cd "$(dirname "$0")/../.."
before=$(realpath "$1")
after=$(realpath "$2")
rounds=${3:-5}
seconds=${4:-10}
dataset=${OBJMEM_DATASET:-$(realpath ../shared/datasets/restaurant)}
[ ! -e cluster ] || { echo "./cluster exists: deploy/cluster.sh stop and remove it first" >&2; exit 1; }
work=$(mktemp -d)
source tests/benchmarks/objmem_servers.sh
trap 'objmem_stop_all; bash deploy/cluster.sh stop >/dev/null 2>&1 || true; rm -rf "$work" cluster' EXIT
# PostgreSQL (and the after build's replicas, which are not used).
bash deploy/cluster.sh start 1 > /dev/null
export PGPASSFILE=$PWD/cluster/pgpass
pg_port=$(cat cluster/pg.port)
declare -A targets
for side in before after; do
  /usr/lib/postgresql/15/bin/createdb -h 127.0.0.1 -p "$pg_port" -U objmem "$side"
  addresses=()
  for i in 0 1 2; do
    build=${!side}
    objmem_start "$build/server/objmem-server" "$work/$side$i.log" \
      --database "postgresql://objmem@127.0.0.1:$pg_port/$side" --log-level warn
    addresses+=("$OBJMEM_ADDRESS")
  done
  targets[$side]="ipv4:$(IFS=,; echo "${addresses[*]}")"
  "$after/client/objmem" info --server "${addresses[0]}" --timeout 60 > /dev/null
done
field() { /usr/bin/python3 -c 'import json,sys; print(json.loads(sys.argv[1])[sys.argv[2]])' "$1" "$2"; }
echo "side,round,teaches_per_s,p50_ms,p99_ms,errors"
for ((round = 1; round <= rounds; round++)); do
  for side in before after; do
    result=$("$after/client/objmem" load --server "${targets[$side]}" --robots 16 \
      --mix teach=1 --duration "$seconds" --noise 0.002 --dataset "$dataset" --json 2> /dev/null)
    echo "$side,$round,$(field "$result" throughput),$(field "$result" p50_ms),$(field "$result" p99_ms),$(field "$result" errors)"
  done
done
