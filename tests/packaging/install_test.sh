#!/usr/bin/env bash
# `cmake --install` into a temporary prefix gives the server, the CLI, the
# lab, the Python package and the C++ client package; a separate project
# that knows only that prefix builds the client example twice (CMake's
# find_package(objmem) and pkg-config's objmem-client) and each build is
# run against the installed server. The client package names no PCL,
# SQLite or libpq, and the installed CLI loads none of them (nor VTK or
# Boost), while the lab does load PCL (so the check sees what it checks).
# Usage: install_test.sh BUILD_DIR SOURCE_DIR
set -euo pipefail
build=$1
source=$2
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
fail() { echo "FAIL: $*"; exit 1; }

prefix=$dir/prefix
cmake --install "$build" --prefix "$prefix" >"$dir/install.log"
# The ROS bridge where the build has it (Debian's ROS development
# packages), and always where ROS is required (CI).
bridge=()
if [ -x "$build/client/ros/objmem-bridge" ] || [ "${OBJMEM_REQUIRE_ROS:-}" = 1 ]; then
  bridge=(bin/objmem-bridge share/objmem/package.xml
    share/objmem/objmem_bridge.launch lib/objmem/objmem-bridge)
fi
for file in sbin/objmem-server bin/objmem bin/objmem-lab "${bridge[@]}" \
    include/objmem/client/memory_client.h include/objmem/cloud/point_cloud.h \
    include/objmem/cloud/scene_cloud.h \
    include/objmem/objmem/v1/perceptual_memory.pb.h \
    include/objmem/objmem/v1/perceptual_memory.grpc.pb.h \
    share/objmem/plot_results.py lib/systemd/system/objmem-server.service \
    etc/default/objmem-server \
    lib/python3/dist-packages/objmem/__init__.py \
    lib/python3/dist-packages/objmem/v1/perceptual_memory_pb2_grpc.py; do
  [ -e "$prefix/$file" ] || fail "cmake --install gave no $file"
done
for name in libobjmem_client.a libobjmem_proto.a objmemConfig.cmake \
    objmemTargets.cmake objmem-client.pc; do
  [ -n "$(find "$prefix" -name "$name")" ] || fail "cmake --install gave no $name"
done
config_dir=$(dirname "$(find "$prefix" -name objmemConfig.cmake)")
if grep -Eil 'pcl|sqlite|libpq|PostgreSQL|Eigen' "$config_dir"/*.cmake \
    "$(find "$prefix" -name objmem-client.pc)"; then
  fail "the client package names a library a client must not need"
fi
grep -q '^objmem ' <<<"$("$prefix/bin/objmem" --version)" || fail "objmem --version"
grep -q '^objmem-lab ' <<<"$("$prefix/bin/objmem-lab" --version)" ||
  fail "objmem-lab --version"
# Whole outputs first: grep -q stops reading early, which under pipefail
# would fail the writer with SIGPIPE.
heavy='libpcl|libvtk|libboost|libsqlite|libpq\.'
cli_libraries=$(ldd "$prefix/bin/objmem")
lab_libraries=$(ldd "$prefix/bin/objmem-lab")
if grep -E "$heavy" <<<"$cli_libraries"; then
  fail "the robot's CLI loads the libraries above"
fi
grep -q libpcl_ <<<"$lab_libraries" ||
  fail "objmem-lab loads no PCL: the check above would see nothing"
echo "the CLI loads $(wc -l <<<"$cli_libraries") libraries, the lab $(wc -l <<<"$lab_libraries")"
help=$("$prefix/bin/objmem" --help)
grep -q objmem-lab <<<"$help" ||
  fail "objmem --help does not send the evaluations to objmem-lab"

# A robot's own project: nothing of objmem but the prefix.
cmake -S "$source/client/examples" -B "$dir/cmake-example" \
  -DCMAKE_PREFIX_PATH="$prefix" -DCMAKE_BUILD_TYPE=Release >"$dir/configure.log" ||
  { cat "$dir/configure.log"; fail "configuring against the installed package"; }
cmake --build "$dir/cmake-example" >"$dir/build.log" ||
  { cat "$dir/build.log"; fail "building against the installed package"; }
grep -q "$prefix" "$dir/cmake-example/CMakeCache.txt" ||
  fail "the example did not use the installed package"
"$source/tests/client/teach_and_recognize_test.sh" \
  "$dir/cmake-example/teach_and_recognize" "$prefix/sbin/objmem-server"

# The same program from pkg-config's flags alone.
pc_dir=$(dirname "$(find "$prefix" -name objmem-client.pc)")
# shellcheck disable=SC2046
c++ -std=c++20 -O1 -o "$dir/pkg-config-example" \
  "$source/client/examples/teach_and_recognize.cc" \
  $(PKG_CONFIG_PATH=$pc_dir pkg-config --cflags --libs objmem-client) ||
  fail "building with pkg-config --cflags --libs objmem-client"
"$source/tests/client/teach_and_recognize_test.sh" \
  "$dir/pkg-config-example" "$prefix/sbin/objmem-server"
echo "ok: installed into $prefix; the example built with CMake and pkg-config"
