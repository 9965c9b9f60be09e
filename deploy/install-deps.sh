#!/usr/bin/env bash
# Installs every Debian 12 package objmem needs to build, test and run.
# Idempotent; run as root on a fresh machine.
set -euo pipefail

packages=(
  build-essential cmake ninja-build ccache pkg-config git ca-certificates
  clang-format clang-14 libclang-rt-14-dev lld
  libpcl-dev libeigen3-dev
  libgrpc++-dev libprotobuf-dev protobuf-compiler protobuf-compiler-grpc
  libsqlite3-dev sqlite3 libssl-dev openssl
  postgresql-15 libpq-dev
  libabsl-dev libcli11-dev libspdlog-dev libfmt-dev nlohmann-json3-dev
  libgtest-dev libgmock-dev libbenchmark-dev libfaiss-dev
  python3 python3-grpcio python3-protobuf python3-matplotlib
  prometheus
  libcpp-httplib-dev chromium chromium-driver python3-selenium wrk
  ros-core python3-rospy python3-sensor-msgs python3-std-msgs
  python3-visualization-msgs python3-numpy
)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  export DEBIAN_FRONTEND=noninteractive
  apt-get update
  apt-get install -y --no-install-recommends "${missing[@]}"
fi
