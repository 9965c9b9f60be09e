#!/usr/bin/env bash
# A local fleet memory: one PostgreSQL 15 and N objmem-server replicas that
# share it, all on loopback.
#
#   deploy/cluster.sh start N   start PostgreSQL (data under ./cluster/) and N
#                               replicas on consecutive ports from
#                               $OBJMEM_CLUSTER_PORT (default 50051); waits
#                               until every replica is SERVING and prints the
#                               gRPC target that spreads calls over them all
#   deploy/cluster.sh stop      stop the replicas, then PostgreSQL
#
# Run as root, PostgreSQL runs as the `postgres` user (it refuses root).
# Needs deploy/install-deps.sh; builds objmem when it is not built yet.
#
# The database has credentials: the role `objmem` gets a random password at
# initdb (scram-sha-256 for every connection, no trust anywhere), kept in
# cluster/pgpass (mode 0600, the libpq password file). The replicas and the
# tools read it from there through PGPASSFILE: no command line, URI or log
# carries it.
set -euo pipefail
cd "$(dirname "$0")/.."
root="$PWD/cluster"
pg_bin=/usr/lib/postgresql/15/bin
server=build/server/objmem-server
cli=build/client/objmem

as_postgres() {
  if [ "$(id -u)" -eq 0 ]; then runuser -u postgres -- "$@"; else "$@"; fi
}

free_port() {
  python3 -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])'
}

start() {
  local count="$1" base="${OBJMEM_CLUSTER_PORT:-50051}"
  [[ "$count" =~ ^[1-9][0-9]*$ ]] || { echo "usage: $0 start N (N >= 1)" >&2; exit 2; }
  [ -x "$pg_bin/initdb" ] || { echo "PostgreSQL 15 is missing: run deploy/install-deps.sh" >&2; exit 1; }
  [ -x "$server" ] || bash deploy/build.sh
  if [ -f "$root/replicas.pid" ]; then
    echo "a cluster runs already (deploy/cluster.sh stop first)" >&2; exit 1
  fi
  mkdir -p "$root/pg" "$root/logs"
  if [ "$(id -u)" -eq 0 ]; then chown postgres "$root/pg"; fi
  if ! as_postgres test -w "$root/pg"; then
    echo "the postgres user cannot write $root/pg (is a parent folder private?)" >&2
    exit 1
  fi
  if [ ! -f "$root/pg/data/PG_VERSION" ]; then
    (umask 077; openssl rand -hex 24 > "$root/password")
    local pwfile="$root/pg/pwfile"
    (umask 077; cp "$root/password" "$pwfile")
    if [ "$(id -u)" -eq 0 ]; then chown postgres "$pwfile"; fi
    as_postgres "$pg_bin/initdb" -A scram-sha-256 --pwfile="$pwfile" -U objmem \
      -E UTF8 --locale=C.UTF-8 -D "$root/pg/data" > "$root/logs/initdb.log"
    rm -f "$pwfile"
  fi
  if [ ! -f "$root/password" ]; then
    echo "$root/pg was made without a password (by an older cluster.sh); remove $root to start afresh" >&2
    exit 1
  fi
  local pg_port
  pg_port="$(free_port)"
  echo "$pg_port" > "$root/pg.port"
  # libpq's password file for this start's port (owner-only, as it demands).
  (umask 077; echo "127.0.0.1:$pg_port:*:objmem:$(cat "$root/password")" > "$root/pgpass")
  export PGPASSFILE="$root/pgpass"
  as_postgres "$pg_bin/pg_ctl" -w -D "$root/pg/data" -l "$root/pg/postgresql.log" \
    -o "-p $pg_port -k $root/pg -c listen_addresses=127.0.0.1" start > /dev/null
  "$pg_bin/createdb" -h 127.0.0.1 -p "$pg_port" -U objmem objmem 2> /dev/null || true
  local uri="postgresql://objmem@127.0.0.1:$pg_port/objmem" addresses=()
  : > "$root/replicas.pid"
  for ((i = 0; i < count; i++)); do
    local port=$((base + i))
    nohup "$server" --listen "127.0.0.1:$port" --database "$uri" \
      > "$root/logs/replica$i.log" 2>&1 &
    echo $! >> "$root/replicas.pid"
    addresses+=("127.0.0.1:$port")
  done
  for address in "${addresses[@]}"; do
    if ! "$cli" info --server "$address" --timeout 60 > /dev/null; then
      echo "replica $address did not come up; see $root/logs" >&2
      stop
      exit 1
    fi
  done
  local target
  target="ipv4:$(IFS=,; echo "${addresses[*]}")"
  echo "$target" > "$root/target"
  echo "PostgreSQL: $uri (password in $root/pgpass: PGPASSFILE=$root/pgpass)"
  echo "$count replicas SERVING; use the target:"
  echo "$target"
}

stop() {
  if [ -f "$root/replicas.pid" ]; then
    while read -r pid; do kill -TERM "$pid" 2> /dev/null || true; done < "$root/replicas.pid"
    while read -r pid; do
      while kill -0 "$pid" 2> /dev/null; do sleep 0.1; done
    done < "$root/replicas.pid"
    rm -f "$root/replicas.pid" "$root/target"
  fi
  if [ -f "$root/pg/data/postmaster.pid" ]; then
    as_postgres "$pg_bin/pg_ctl" -w -D "$root/pg/data" -m fast stop > /dev/null
  fi
  echo "cluster stopped (data kept in $root)"
}

case "${1:-}" in
  start) start "${2:-}" ;;
  stop) stop ;;
  *) echo "usage: $0 start N | stop" >&2; exit 2 ;;
esac
