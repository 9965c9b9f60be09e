#!/usr/bin/env bash
# The layers hold: each room's sources see their own headers and those of
# the rooms their target links, and nothing else. For each (target, header)
# pair below, a one-line file including the header is preprocessed with
# exactly the target's include directories, as CMake computes them (written
# to INCLUDES by tests/CMakeLists.txt, one line per target): the allowed
# includes must resolve, every header they reach included, and the forbidden
# ones must fail. Preprocessing is the whole question (which headers a room
# can reach), and a tenth of compiling them (36 s of a cold CI run's suite).
# Usage: layers_test.sh CXX INCLUDES
set -euo pipefail
cxx=$1
includes=$(realpath "$2")
source_dir=$(cd "$(dirname "$0")/.." && pwd)
# Quoted includes from standard input are looked up in the working folder
# first: compile from an empty one.
scratch=$(mktemp -d)
trap 'rm -rf "$scratch"' EXIT
cd "$scratch"
check() {  # target header expect(ok|fail)
  local target=$1 header=$2 expect=$3 flags=() got
  local dirs
  dirs=$(awk -v t="$target" '$1 == t { for (i = 2; i <= NF; ++i) print $i }' \
    "$includes" | awk '!seen[$0]++')
  if [[ -z $dirs ]]; then
    echo "FAIL: no include directories for $target in $includes"
    return 1
  fi
  while read -r dir; do flags+=(-I "$dir"); done <<<"$dirs"
  if echo "#include \"$header\"" |
      "$cxx" -std=c++20 -E -x c++ "${flags[@]}" - >/dev/null 2>&1; then
    got=ok
  else
    got=fail
  fi
  if [[ $got != "$expect" ]]; then
    echo "FAIL: objmem $target including $header: expected $expect, got $got"
    return 1
  fi
  echo "ok: $target $header -> $got"
}
status=0
check objmem_recognition recognition/good_descriptor.h ok || status=1
check objmem_recognition cloud/point_cloud.h ok || status=1
check objmem_recognition memory/perceptual_memory.h fail || status=1
check objmem_recognition storage/memory_store.h fail || status=1
check objmem_scene scene/table_top_segmentation.h ok || status=1
check objmem_scene recognition/object_view.h ok || status=1
check objmem_scene memory/perceptual_memory.h fail || status=1
check objmem_scene objmem/v1/perceptual_memory.pb.h fail || status=1
check objmem_memory memory/perceptual_memory.h ok || status=1
check objmem_memory scene/scene_options.h fail || status=1
check objmem_memory cloud_io/cloud_io.h fail || status=1
check objmem_memory server/write_pipeline.h fail || status=1
check objmem_tracking tracking/tracker.h ok || status=1
check objmem_tracking scene/scene_object.h ok || status=1
check objmem_tracking objmem/v1/perceptual_memory.pb.h fail || status=1
check objmem_tracking server/scene_recognizer.h fail || status=1
check objmem_tracking storage/memory_store.h fail || status=1
check objmem_memory tracking/tracker.h fail || status=1
check objmem_scene tracking/tracker.h fail || status=1
check objmem_cloud_io cloud_io/cloud_io.h ok || status=1
check objmem_cloud_io recognition/good_descriptor.h fail || status=1
check objmem_client client/memory_client.h ok || status=1
check objmem_client recognition/object_view.h fail || status=1
check objmem_client memory/perceptual_memory.h fail || status=1
check objmem_client storage/memory_store.h fail || status=1
check objmem_storage storage/memory_store.h ok || status=1
check objmem_storage server/auth.h fail || status=1
check objmem_http http/http_gateway.h ok || status=1
check objmem_http cloud_io/cloud_io.h ok || status=1
check objmem_http server/objmem_server.h fail || status=1
check objmem_http memory/perceptual_memory.h fail || status=1
check objmem_http storage/memory_store.h fail || status=1
check objmem_server server/perceptual_memory_service.h ok || status=1
check objmem_server scene/scene_detection.h ok || status=1
check objmem_server http/http_gateway.h ok || status=1
check objmem_server cli/recognition_flags.h fail || status=1
check objmem_server evaluation/simulated_teacher.h fail || status=1
check objmem_evaluation evaluation/memory_server_agent.h ok || status=1
check objmem_evaluation storage/memory_store.h fail || status=1
check objmem_evaluation tracking/tracker.h ok || status=1
# The ROS bridge sees the client and, as the robot's CLI, cloud_io (the one
# PointCloud2 decoder), and nothing of the server's side: checked where it
# is built, and required to be where ROS is (CI).
if grep -q '^objmem-bridge ' "$includes" || [ "${OBJMEM_REQUIRE_ROS:-}" = 1 ]; then
  check objmem-bridge client/memory_client.h ok || status=1
  check objmem-bridge server/objmem_server.h fail || status=1
  check objmem-bridge scene/table_top_segmentation.h fail || status=1
  check objmem-bridge cloud_io/point_cloud2.h ok || status=1
  check objmem-bridge memory/perceptual_memory.h fail || status=1
fi
# And the build itself: no target exports the repository root.
if grep -rn 'include_directories(.*PROJECT_SOURCE_DIR}[) ]' \
    "$source_dir" --include=CMakeLists.txt | grep -v '/proto/'; then
  echo "FAIL: a target exports the repository root"
  status=1
fi
exit $status
