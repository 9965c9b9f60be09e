#!/usr/bin/env bash
# The main job on a fresh Debian 12 machine, as root: install and build what
# the server and the CLI need (no test packages, no test targets), and run
# objmem-server on its embedded default (SQLite in ./data, 127.0.0.1:50051).
# Extra arguments go to the server (objmem-server --help lists them).
set -euo pipefail
cd "$(dirname "$0")/.."
bash deploy/install-deps.sh server
bash deploy/build.sh server
exec ./build/server/objmem-server --listen 127.0.0.1:50051 --data-dir ./data "$@"
