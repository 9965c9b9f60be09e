#!/usr/bin/env bash
# Issue 25 §3, a replica's start: how long a server takes from its launch
# to SERVING on a large SQLite memory. Loopback only; one line per
# measurement, appended to DIR/restart.log (DIR defaults to
# /tmp/objmem-restart), the servers' logs to DIR/server.log.
#
#   restart_benchmark.sh grow BUILD MEMORY SIZE [DATASET]
#     BUILD's server grows the memory in folder MEMORY to SIZE instances
#     (16 robots teaching the dataset's views with 2 mm noise), then stops.
#   restart_benchmark.sh grow-serve NAME BUILD MEMORY SIZE SECONDS [DATASET]
#     grow, then serve as below twice from the same server, never
#     restarted: a fleet's memory that grew while it served.
#   restart_benchmark.sh start NAME BUILD MEMORY cold|warm
#     BUILD's server starts on MEMORY (upgrading its schema if BUILD's is
#     newer): seconds to SERVING, the load's own milliseconds, RSS and the
#     file's size. "cold" drops the page cache first (a start after a
#     reboot; root only); "warm" keeps what the last run left in it.
#   restart_benchmark.sh serve NAME BUILD MEMORY SECONDS [DATASET]
#     BUILD's server starts on MEMORY, then 16 robots recognize the
#     dataset's views re-observed with 2 mm noise for SECONDS: the seconds
#     to SERVING, the answered rate and latencies, and RSS (with its
#     anonymous and file-backed parts) at SERVING and after the load.
#
# MEMORY_LIMIT=BYTES runs the server in a memory cgroup of its own with
# that limit (v2's memory.max, or v1's memory.limit_in_bytes; root only),
# which counts the page cache it fills as well as its own memory.
set -euo pipefail
cd "$(dirname "$0")/../.."
out=$(realpath -m "${DIR:-/tmp/objmem-restart}")
mkdir -p "$out"
log=$out/restart.log
pid=

limited=  # the cgroup folder MEMORY_LIMIT made, removed at the end
if [ -n "${MEMORY_LIMIT:-}" ]; then
  if [ -f /sys/fs/cgroup/cgroup.controllers ]; then
    limited=/sys/fs/cgroup/objmem-benchmark-$$
    mkdir "$limited"
    echo "$MEMORY_LIMIT" >"$limited/memory.max"
  else
    limited=/sys/fs/cgroup/memory/objmem-benchmark-$$
    mkdir "$limited"
    echo "$MEMORY_LIMIT" >"$limited/memory.limit_in_bytes"
  fi
fi
trap '[ -n "$pid" ] && kill "$pid" 2>/dev/null; [ -n "$pid" ] && wait "$pid";
  [ -n "$limited" ] && rmdir "$limited"; true' EXIT
trap 'exit 143' TERM INT  # so that the EXIT trap runs

start_server() {  # BUILD MEMORY: launches it; sets pid, address and began
  rm -f "$2.port"
  began=$(date +%s.%N)
  # The subshell joins the cgroup, then becomes the server.
  (
    [ -z "$limited" ] || echo "$BASHPID" >"$limited/cgroup.procs"
    exec "$1/server/objmem-server" --listen 127.0.0.1:0 --data-dir "$2" \
      --port-file "$2.port" >>"$out/server.log" 2>&1
  ) &
  pid=$!
  # (Not objmem_servers.sh's objmem_start: the server runs in the cgroup's
  # subshell.) A server that exits before listening ends the run.
  until [ -s "$2.port" ]; do
    if ! kill -0 "$pid" 2>/dev/null; then
      echo "the server exited before listening (see $out/server.log)" >&2
      exit 1
    fi
    sleep 0.01
  done
  address="127.0.0.1:$(cat "$2.port")"
}
wait_serving() {  # BUILD: seconds from the launch to the first answer
  until "$1/client/objmem" info --server "$address" >/dev/null 2>&1; do
    if ! kill -0 "$pid" 2>/dev/null; then
      echo "the server died before SERVING (see $out/server.log)" >&2
      exit 1
    fi
    sleep 0.05
  done
  echo "$(date +%s.%N) - $began" | bc
}
memory_of() {  # PID: its RSS, and of it the anonymous and file-backed parts
  awk '/^VmRSS/ {r = $2} /^RssAnon/ {a = $2} /^RssFile/ {f = $2}
    END {printf "rss %.0f anon %.0f file %.0f\n", r * 1024, a * 1024, f * 1024}' \
    "/proc/$1/status"
}
stop_server() {
  kill -TERM "$pid"
  wait "$pid" || true
  pid=
}

grow() {  # BUILD SIZE DATASET: teaches the running server SIZE views
  echo "grow $2 $("$1/client/objmem" load --server "$address" \
    --robots 16 --duration 86400 --requests "$2" --mix teach=1 \
    --noise 0.002 --dataset "$3" --json 2>/dev/null)" | tee -a "$log"
}
serve() {  # NAME BUILD SECONDS DATASET SERVING: 16 robots recognize
  local serving after result
  serving=$(memory_of "$pid")
  result=$("$2/client/objmem" load --server "$address" --robots 16 \
    --duration "$3" --mix recognize=1 --noise 0.002 \
    --dataset "$4" --json 2>/dev/null)
  after=$(memory_of "$pid")
  echo "$1 serve serving_s $5 at_serving $serving after $after $result" |
    tee -a "$log"
}

case "$1" in
  grow)
    build=$(realpath "$2") memory=$(realpath -m "$3") size=$4
    dataset=$(realpath "${5:-../shared/datasets/restaurant}")
    start_server "$build" "$memory"
    wait_serving "$build" >/dev/null
    grow "$build" "$size" "$dataset"
    stop_server
    ;;
  grow-serve)
    name=$2 build=$(realpath "$3") memory=$(realpath -m "$4") size=$5
    seconds=$6 dataset=$(realpath "${7:-../shared/datasets/restaurant}")
    start_server "$build" "$memory"
    wait_serving "$build" >/dev/null
    grow "$build" "$size" "$dataset"
    # Twice: right after the growth, and after as long again.
    serve "$name-1" "$build" "$seconds" "$dataset" grown
    serve "$name-2" "$build" "$seconds" "$dataset" grown
    stop_server
    ;;
  start)
    name=$2 build=$(realpath "$3") memory=$(realpath "$4") cache=$5
    if [ "$cache" = cold ]; then
      sync
      echo 3 >/proc/sys/vm/drop_caches
    fi
    start_server "$build" "$memory"
    seconds=$(wait_serving "$build")
    rss=$(memory_of "$pid")
    stop_server
    loaded=$(grep -o 'loaded in [0-9]* ms' "$out/server.log" | tail -1)
    echo "$name $cache serving_s $seconds ${loaded// /_} $rss" \
      "file_bytes $(stat -c %s "$memory"/*.db | paste -sd+ | bc)" | tee -a "$log"
    ;;
  serve)
    name=$2 build=$(realpath "$3") memory=$(realpath "$4") seconds=$5
    dataset=$(realpath "${6:-../shared/datasets/restaurant}")
    start_server "$build" "$memory"
    started=$(wait_serving "$build")
    serve "$name" "$build" "$seconds" "$dataset" "$started"
    stop_server
    ;;
  *)
    echo "usage: $0 grow BUILD MEMORY SIZE [DATASET] | grow-serve NAME BUILD MEMORY SIZE SECONDS [DATASET] | start NAME BUILD MEMORY cold|warm | serve NAME BUILD MEMORY SECONDS [DATASET]" >&2
    exit 2
    ;;
esac
