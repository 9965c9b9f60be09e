#!/usr/bin/env bash
# The main job on a fresh Debian 12 machine, as root: install, build, run.
set -euo pipefail
cd "$(dirname "$0")/.."
bash deploy/install-deps.sh
bash deploy/build.sh
exec ./build/client/objmem describe --json --color-space hsv tests/data/cup/cup_0.pcd
