#!/usr/bin/env bash
# pip install ./client/python into a fresh virtual environment beside
# Debian's grpcio (--system-site-packages), offline (--no-index
# --no-build-isolation): `import objmem` then comes from the venv, with the
# objmem.v1 stubs generated inside the package, and teaches and recognizes
# against a real server.
# Usage: python_package_test.sh SOURCE_DIR SERVER
set -euo pipefail
source=$1
server=$2
dir=$(mktemp -d)
trap 'kill "$pid" 2>/dev/null || true; wait "$pid" 2>/dev/null || true; rm -rf "$dir"' EXIT
pid=
fail() { echo "FAIL: $*"; exit 1; }

# pip builds in the tree; a copy keeps the checkout clean and shows that
# the package needs only its folder and the one .proto.
mkdir -p "$dir/src/client" "$dir/src/proto/objmem/v1"
cp -r "$source/client/python" "$dir/src/client/python"
cp "$source/CMakeLists.txt" "$dir/src/"
cp "$source/proto/objmem/v1/perceptual_memory.proto" "$dir/src/proto/objmem/v1/"
/usr/bin/python3 -m venv --system-site-packages "$dir/venv"
env -u PYTHONPATH "$dir/venv/bin/pip" install --no-index --no-build-isolation \
  --quiet "$dir/src/client/python" || fail "pip install ./client/python"
grep -q . <<<"$(find "$dir/src/client/python/objmem" -name '*_pb2*.py')" &&
  fail "the build wrote the stubs among the package's sources"

"$server" --listen 127.0.0.1:0 --port-file "$dir/port" --data-dir "$dir/data" \
  --log-level warn &
pid=$!
for _ in $(seq 100); do [ -s "$dir/port" ] && break; sleep 0.1; done
[ -s "$dir/port" ] || fail "the server did not start"

cd "$dir"
env -u PYTHONPATH "$dir/venv/bin/python" \
  "$source/tests/packaging/teach_and_recognize.py" \
  "127.0.0.1:$(cat "$dir/port")" "$dir/venv" ||
  fail "the pip-installed package against the server"
