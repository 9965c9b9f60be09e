#!/usr/bin/env bash
# Configures and builds objmem (Release) into ./build. Expects the packages
# of deploy/install-deps.sh (its `server` set for `build.sh server`). Uses
# every core (nproc); PCL headers stay in a few translation units so the
# build fits a 2-core CI machine.
#   deploy/build.sh server   objmem-server and objmem only (deploy/main.sh)
#   deploy/build.sh [all]    every target: tests and benchmarks too
#   deploy/build.sh shipped  every target but the rooms' unit suites
#                            (OBJMEM_BUILD_UNIT_SUITES): the test command's
#                            Release pass (deploy/test.sh)
set -euo pipefail
cd "$(dirname "$0")/.."
case "${1:-all}" in
  server) options=(-DOBJMEM_BUILD_TESTS=OFF -DOBJMEM_BUILD_BENCHMARKS=OFF)
          targets=(--target objmem-server objmem) ;;
  all) options=(-DOBJMEM_BUILD_TESTS=ON -DOBJMEM_BUILD_BENCHMARKS=ON
             -DOBJMEM_BUILD_UNIT_SUITES=ON) targets=() ;;
  shipped) options=(-DOBJMEM_BUILD_TESTS=ON -DOBJMEM_BUILD_BENCHMARKS=ON
                    -DOBJMEM_BUILD_UNIT_SUITES=OFF) targets=() ;;
  *) echo "usage: deploy/build.sh [server|all|shipped]" >&2; exit 2 ;;
esac
# A fresh build directory uses Ninja; an existing one keeps its generator.
generator=()
[ -f build/CMakeCache.txt ] || generator=(-G Ninja)
cmake -S . -B build "${generator[@]}" -DCMAKE_BUILD_TYPE=Release \
  -DOBJMEM_WERROR="${OBJMEM_WERROR:-OFF}" "${options[@]}"
cmake --build build --parallel "$(nproc)" "${targets[@]}"
