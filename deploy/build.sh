#!/usr/bin/env bash
# Configures and builds objmem (Release) into ./build. Expects the packages
# of deploy/install-deps.sh. Uses every core (nproc); PCL headers stay in a few
# translation units so the build fits a 2-core CI machine.
set -euo pipefail
cd "$(dirname "$0")/.."
# A fresh build directory uses Ninja; an existing one keeps its generator.
generator=()
[ -f build/CMakeCache.txt ] || generator=(-G Ninja)
cmake -S . -B build "${generator[@]}" -DCMAKE_BUILD_TYPE=Release \
  -DOBJMEM_WERROR="${OBJMEM_WERROR:-OFF}"
cmake --build build --parallel "$(nproc)"
