# Sourced by the benchmark scripts: objmem-server processes on loopback,
# each started on port 0 and stopped by its PID, every wait bounded.
#
#   objmem_start SERVER LOG [FLAGS...]
#       starts the binary SERVER with --listen 127.0.0.1:0 and FLAGS, its
#       output appended to LOG; returns once it listens, with OBJMEM_PID and
#       OBJMEM_ADDRESS (127.0.0.1:PORT) set, and OBJMEM_HTTP_ADDRESS too when
#       FLAGS have --http-listen. Fails, with the log's tail on stderr, when
#       the server exits first or is not listening within
#       $OBJMEM_START_SECONDS (60).
#   objmem_stop [PID [SIGNAL]]
#       sends SIGNAL (TERM) to PID (the last started) and waits for it to
#       exit, at most $OBJMEM_STOP_SECONDS (30), then kills it.
#   objmem_stop_all
#       stops every server this shell started (for an EXIT trap).

OBJMEM_STARTED=()

objmem_start() {
  local server=$1 log=$2
  shift 2
  local ports
  ports=$(mktemp -d)
  local http=()
  case " $* " in *" --http-listen "*) http=(--http-port-file "$ports/http") ;; esac
  "$server" --listen 127.0.0.1:0 --port-file "$ports/grpc" "${http[@]}" "$@" \
    >>"$log" 2>&1 &
  OBJMEM_PID=$!
  OBJMEM_STARTED+=("$OBJMEM_PID")
  local deadline=$((SECONDS + ${OBJMEM_START_SECONDS:-60}))
  until [ -s "$ports/grpc" ] && { [ ${#http[@]} -eq 0 ] || [ -s "$ports/http" ]; }; do
    if ! kill -0 "$OBJMEM_PID" 2>/dev/null; then
      echo "objmem_start: $server exited before listening; $log ends:" >&2
      tail -n 20 "$log" >&2
      rm -rf "$ports"
      return 1
    fi
    if [ "$SECONDS" -ge "$deadline" ]; then
      echo "objmem_start: $server not listening within ${OBJMEM_START_SECONDS:-60} s; $log ends:" >&2
      tail -n 20 "$log" >&2
      objmem_stop "$OBJMEM_PID" KILL
      rm -rf "$ports"
      return 1
    fi
    sleep 0.02
  done
  OBJMEM_ADDRESS="127.0.0.1:$(cat "$ports/grpc")"
  OBJMEM_HTTP_ADDRESS=
  [ ${#http[@]} -eq 0 ] || OBJMEM_HTTP_ADDRESS="127.0.0.1:$(cat "$ports/http")"
  rm -rf "$ports"
}

objmem_stop() {
  local pid=${1:-$OBJMEM_PID} signal=${2:-TERM}
  kill -0 "$pid" 2>/dev/null || return 0
  kill "-$signal" "$pid" 2>/dev/null || true
  local deadline=$((SECONDS + ${OBJMEM_STOP_SECONDS:-30}))
  while kill -0 "$pid" 2>/dev/null; do
    if [ "$SECONDS" -ge "$deadline" ]; then
      kill -KILL "$pid" 2>/dev/null || true
      break
    fi
    sleep 0.05
  done
  wait "$pid" 2>/dev/null || true
}

objmem_stop_all() {
  local pid
  for pid in "${OBJMEM_STARTED[@]}"; do objmem_stop "$pid"; done
}
