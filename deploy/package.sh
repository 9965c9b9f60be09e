#!/usr/bin/env bash
# The Debian packages, for this machine's architecture, on Debian 12 as
# root: installs what building them takes, builds the server, the CLI and
# the clients into ./build (or reuses it), and writes into OUT (default
# build/packages):
#   objmem-server_VERSION-1_ARCH.deb   the server and its systemd unit
#   objmem-client_VERSION-1_ARCH.deb   the CLI (no PCL), the C++ client
#                                      library and its CMake package and
#                                      pkg-config file
#   objmem-lab_VERSION-1_ARCH.deb      the evaluations and descriptions
#   python3-objmem_VERSION-1_all.deb   the Python client
#   objmem-ros_VERSION-1_ARCH.deb      the ROS 1 bridge node
# then checks them with lintian (deploy/debian/lintian.txt explains what it
# still says). CPack's DEB generator makes them from the install rules
# (cmake/packaging.cmake), so a file is said to go somewhere once; Depends
# come from the binaries (dpkg-shlibdeps). Install: apt install ./OUT/*.deb
set -euo pipefail
cd "$(dirname "$0")/.."
out=$(realpath -m "${1:-build/packages}")
bash deploy/install-deps.sh package
if [ ! -f build/CMakeCache.txt ]; then
  bash deploy/build.sh server
fi
# A build configured before help2man was installed looks again, so that
# the manual pages are made.
if grep -q '^OBJMEM_HELP2MAN:FILEPATH=.*NOTFOUND' build/CMakeCache.txt; then
  cmake -S . -B build -U OBJMEM_HELP2MAN >/dev/null
fi
cmake --build build --parallel "$(nproc)" --target objmem-server objmem objmem-lab \
  objmem_client objmem_python_proto objmem-bridge objmem_man objmem_changelog
rm -rf "$out"
mkdir -p "$out"
cpack --config build/CPackConfig.cmake -B "$out/cpack" >"$out/cpack.log"
mv "$out"/cpack/*.deb "$out"/
rm -rf "$out/cpack"
ls -1 "$out"/*.deb
lintian --no-tag-display-limit "$out"/*.deb >"$out/lintian.log" 2>&1 || true
cat "$out/lintian.log"
explained=$(grep -v '^#' deploy/debian/lintian.txt | cut -d: -f1 | grep .)
if grep -E '^[EW]: ' "$out/lintian.log" | grep -vFf <(echo "$explained") >&2; then
  echo "package.sh: lintian reports the errors or warnings above" \
    "(lintian --info explains them)" >&2
  exit 1
fi
