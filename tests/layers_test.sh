#!/usr/bin/env bash
# The layers hold: each room's target sees its own headers and those of the
# rooms it links, and nothing else. For each (target, header) pair below, a
# one-line file including the header is compiled with exactly the target's
# include directories (as CMake gives them to its sources): the allowed
# includes must compile and the forbidden ones must fail.
# Usage: layers_test.sh CXX BUILD_DIR
set -euo pipefail
cxx=$1
build=$2
rooms=$build/rooms
absl=/usr/include
# A room's include roots: its own and those of the rooms below it.
declare -A below=(
  [cloud]="cloud"
  [recognition]="recognition cloud"
  [memory]="memory recognition cloud"
  [cloud_io]="cloud_io cloud"
  [client]="client cloud"
  [evaluation]="evaluation memory recognition client cloud"
  [storage]="storage memory recognition cloud"
  [server]="server storage memory recognition cloud"
)
proto="-isystem $build/proto -I $(dirname "$0")/../proto"
check() {  # room header expect(ok|fail)
  local room=$1 header=$2 expect=$3 flags=()
  for r in ${below[$room]}; do flags+=(-I "$rooms/$r"); done
  [[ $room == client || $room == server || $room == evaluation ]] && flags+=($proto)
  if echo "#include \"$header\"" | "$cxx" -std=c++20 -fsyntax-only -x c++ \
      "${flags[@]}" -isystem /usr/include/pcl-1.13 -isystem /usr/include/eigen3 - \
      >/dev/null 2>&1; then got=ok; else got=fail; fi
  if [[ $got != "$expect" ]]; then
    echo "FAIL: $room including $header: expected $expect, got $got"
    return 1
  fi
  echo "ok: $room $header -> $got"
}
status=0
check cloud cloud/point_cloud.h ok || status=1
check recognition recognition/good_descriptor.h ok || status=1
check recognition memory/perceptual_memory.h fail || status=1
check recognition storage/memory_store.h fail || status=1
check memory memory/perceptual_memory.h ok || status=1
check memory cloud_io/cloud_io.h fail || status=1
check memory server/write_pipeline.h fail || status=1
check cloud_io cloud_io/cloud_io.h ok || status=1
check cloud_io recognition/good_descriptor.h fail || status=1
check client client/memory_client.h ok || status=1
check client recognition/object_view.h fail || status=1
check client memory/perceptual_memory.h fail || status=1
check client storage/memory_store.h fail || status=1
check storage storage/memory_store.h ok || status=1
check storage server/auth.h fail || status=1
check server server/perceptual_memory_service.h ok || status=1
check server cli/recognition_flags.h fail || status=1
check server evaluation/simulated_teacher.h fail || status=1
check evaluation evaluation/memory_server_agent.h ok || status=1
check evaluation storage/memory_store.h fail || status=1
# And the build itself: no target exports the repository root.
if grep -rn 'include_directories(.*PROJECT_SOURCE_DIR}[) ]' \
    "$(dirname "$0")/.." --include=CMakeLists.txt | grep -v '/proto/'; then
  echo "FAIL: a target exports the repository root"
  status=1
fi
exit $status
