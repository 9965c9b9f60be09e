#!/usr/bin/env bash
# The client example against a real objmem-server on loopback: it must print
# "box box" and "cylinder cylinder", and link no PCL, Eigen or SQLite.
# Usage: teach_and_recognize_test.sh EXAMPLE SERVER
set -euo pipefail
example=$1
server=$2
dir=$(mktemp -d)
trap 'kill "$pid" 2>/dev/null || true; wait "$pid" 2>/dev/null || true; rm -rf "$dir"' EXIT
"$server" --listen 127.0.0.1:0 --port-file "$dir/port" --data-dir "$dir/data" \
  --log-level warn &
pid=$!
for _ in $(seq 100); do [ -s "$dir/port" ] && break; sleep 0.1; done
out=$("$example" --server "127.0.0.1:$(cat "$dir/port")")
echo "$out"
expected=$'box box\ncylinder cylinder'
if [ "$out" != "$expected" ]; then
  echo "FAIL: expected '$expected'"
  exit 1
fi
libs=$(ldd "$example")
if grep -Ei 'libpcl|libsqlite|libvtk|libboost|libflann' <<<"$libs"; then
  echo "FAIL: the example links a library the client must not need"
  exit 1
fi
# Eigen is header-only: its absence is seen in the symbols instead.
if grep -q 'Eigen::' <<<"$(nm -C "$example")"; then
  echo "FAIL: the example contains Eigen code"
  exit 1
fi
echo "ok: links $(wc -l <<<"$libs") libraries, none of PCL, SQLite or Eigen"
