#!/usr/bin/env bash
# Installs the Debian 12 packages objmem needs. Idempotent; run as root on a
# fresh machine.
#   deploy/install-deps.sh server   what building and running objmem-server
#                                   and objmem takes (deploy/main.sh)
#   deploy/install-deps.sh package  the server's and what making the Debian
#                                   packages takes (deploy/package.sh)
#   deploy/install-deps.sh build    the server's and what configuring and
#                                   building every target takes (tests and
#                                   benchmarks; deploy/test.sh installs the
#                                   rest beside that build)
#   deploy/install-deps.sh [all]    that and everything the tests, the
#                                   benchmarks, the sanitizer and fuzz builds
#                                   and the format check use (deploy/test.sh)
set -euo pipefail

server_packages=(
  build-essential cmake ninja-build ccache pkg-config git ca-certificates lld
  libpcl-dev libeigen3-dev
  libgrpc++-dev libprotobuf-dev protobuf-compiler protobuf-compiler-grpc
  libsqlite3-dev libssl-dev openssl libpq-dev
  libabsl-dev libcli11-dev libspdlog-dev libfmt-dev nlohmann-json3-dev
  libcpp-httplib-dev
)
# The ROS bridge node's (roscpp, its messages, tf2): built wherever every
# target is, and packaged (objmem-ros).
ros_packages=(
  libroscpp-dev libsensor-msgs-dev libvisualization-msgs-dev libtf2-ros-dev
)
# What configuring and building the tests and benchmarks needs beyond the
# server's (CMake looks for python3 and help2man).
build_packages=(
  libgtest-dev libgmock-dev libbenchmark-dev libfaiss-dev python3 help2man
  "${ros_packages[@]}"
)
test_packages=(
  clang-format clang-14 libclang-rt-14-dev
  sqlite3 postgresql-15
  python3-grpcio python3-protobuf python3-matplotlib python3-numpy
  prometheus
  chromium chromium-driver python3-selenium wrk
  ros-core python3-rospy python3-sensor-msgs python3-std-msgs
  python3-visualization-msgs python3-tf2-ros
)
# Building and checking the Debian packages (deploy/package.sh), and the
# tests that install them: the manual pages from --help, dpkg-shlibdeps,
# lintian, systemd-analyze, and a venv for the pip-installed client.
package_packages=(
  help2man dpkg-dev lintian systemd python3-venv python3-setuptools
  python3-wheel python3-pip
)
# A test machine's sets (CI's) unpack without dpkg's fsync before each of
# their ~100,000 files' renames (--force-unsafe-io, as container builds do;
# BENCHMARKS.md, "the cold CI run from a fresh machine"). A power loss
# mid-install can then leave empty files, so a server's own sets keep
# dpkg's safe writes.
set_name=${1:-all}
case "$set_name" in
  server) packages=("${server_packages[@]}") ;;
  package) packages=("${server_packages[@]}" "${ros_packages[@]}"
                     "${package_packages[@]}") ;;
  build) packages=("${server_packages[@]}" "${build_packages[@]}") ;;
  all) packages=("${server_packages[@]}" "${build_packages[@]}"
                 "${test_packages[@]}" "${package_packages[@]}") ;;
  *) echo "usage: deploy/install-deps.sh [server|package|build|all]" >&2; exit 2 ;;
esac
dpkg_io=()
case "$set_name" in
  build|all) dpkg_io=(-o Dpkg::Options::=--force-unsafe-io) ;;
esac

missing=()
for p in "${packages[@]}"; do
  grep -q "install ok installed" <<<"$(dpkg-query -W -f='${Status}' "$p" 2>/dev/null)" || missing+=("$p")
done
if ((${#missing[@]})); then
  export DEBIAN_FRONTEND=noninteractive
  apt-get update
  apt-get install -y --no-install-recommends "${dpkg_io[@]}" "${missing[@]}"
fi
