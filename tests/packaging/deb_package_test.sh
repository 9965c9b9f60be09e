#!/usr/bin/env bash
# The Debian packages as an operator meets them, on this machine (root):
# deploy/package.sh builds them (lintian checked there); apt-get installs
# them from the files, their Depends resolved from Debian; systemd-analyze
# verify accepts the unit; the unit's ExecStart runs as systemd would run it
# here (PID 1 is not systemd: its dynamic user, environment file, state and
# working directory, no new privileges) and serves the installed CLI and
# Python package; SIGTERM stops it cleanly. Purging then leaves the
# machine's files as they were, but for the memory in /var/lib/objmem,
# which purging keeps (deploy/debian/server/postrm).
# Exits 77 (SKIPPED) when not root, unless OBJMEM_REQUIRE_PACKAGES=1 (CI).
# Usage: deb_package_test.sh SOURCE_DIR
set -euo pipefail
source=$1
if [ "$(id -u)" != 0 ]; then
  echo "installing packages needs root"
  [ "${OBJMEM_REQUIRE_PACKAGES:-}" = 1 ] && exit 1
  exit 77
fi
for installed in objmem-server objmem-client objmem-lab python3-objmem objmem-ros; do
  if grep -q installed <<<"$(dpkg-query -W -f='${Status}' "$installed" 2>/dev/null)"; then
    echo "FAIL: $installed is installed already: this test installs and purges it"
    exit 1
  fi
done
if [ -e /var/lib/objmem ] || [ -e /var/lib/private/objmem ]; then
  echo "FAIL: /var/lib/objmem exists: this test would share a memory it did not make"
  exit 1
fi
dir=$(mktemp -d)
pid=
private_mounted=
cleanup() {
  [ -n "$pid" ] && kill "$pid" 2>/dev/null && wait "$pid" 2>/dev/null
  [ -n "$private_mounted" ] && umount /var/lib/private
  apt-get purge -y -q objmem-server objmem-client objmem-lab python3-objmem objmem-ros >/dev/null 2>&1 || true
  rm -rf /var/lib/objmem /var/lib/private/objmem "$dir"
  [ -n "$(ls -A /var/lib/private 2>/dev/null)" ] || rmdir /var/lib/private 2>/dev/null || true
}
trap cleanup EXIT
fail() { echo "FAIL: $*"; exit 1; }

# What the machine holds, but for the package manager's own records.
snapshot() {
  find /etc /usr /opt /srv /var/lib /var/cache /lib /bin /sbin -xdev \
    \( -path /var/lib/dpkg -o -path /var/lib/apt -o -path /var/cache/apt \
       -o -path /var/cache/debconf -o -path /var/cache/man -o -path /etc/ld.so.cache \) \
    -prune -o -print 2>/dev/null | sort
}

bash "$source/deploy/package.sh" "$dir/packages" >"$dir/package.log" 2>&1 ||
  { cat "$dir/package.log"; fail "deploy/package.sh"; }
debs=("$dir"/packages/*.deb)
[ "${#debs[@]}" = 5 ] || fail "expected five packages, got ${debs[*]}"
for deb in "${debs[@]}"; do
  echo "$(basename "$deb"): $(dpkg-deb -f "$deb" Depends)"
done
grep -q 'libgrpc++' <<<"$(dpkg-deb -f "$dir"/packages/objmem-server_*.deb Depends)" ||
  fail "objmem-server's Depends were not computed from its libraries"
dpkg-deb -c "$dir"/packages/objmem-client_*.deb | grep -Ei 'pcl|sqlite' &&
  fail "objmem-client ships PCL or SQLite files"
# The robot's package needs neither, and the lab's does need PCL.
dpkg-deb -f "$dir"/packages/objmem-client_*.deb Depends |
  grep -Ei 'pcl|vtk|boost|sqlite|libpq' &&
  fail "objmem-client depends on PCL, VTK, Boost, SQLite or libpq"
grep -q 'libpcl' <<<"$(dpkg-deb -f "$dir"/packages/objmem-lab_*.deb Depends)" ||
  fail "objmem-lab's Depends do not name PCL"
# The bridge is a roscpp node: ROS's libraries, and PCL's never.
grep -q 'libroscpp' <<<"$(dpkg-deb -f "$dir"/packages/objmem-ros_*.deb Depends)" ||
  fail "objmem-ros's Depends do not name roscpp"
dpkg-deb -f "$dir"/packages/objmem-ros_*.deb Depends | grep -Ei 'pcl|vtk|sqlite|libpq' &&
  fail "objmem-ros depends on PCL, VTK, SQLite or libpq"

snapshot >"$dir/before"
export DEBIAN_FRONTEND=noninteractive
apt-get install -y -q --no-install-recommends "${debs[@]}" >"$dir/apt.log" 2>&1 ||
  { cat "$dir/apt.log"; fail "apt-get install ./*.deb"; }
unit=$(dpkg -L objmem-server | grep "/objmem-server.service$")
systemd-analyze verify "$unit" || fail "systemd-analyze verify $unit"

# The unit as systemd runs it: DynamicUser=yes, StateDirectory=objmem
# (/var/lib/private/objmem, reached as /var/lib/objmem), its
# EnvironmentFile and WorkingDirectory, NoNewPrivileges.
property() { sed -n "s/^$1=//p" "$unit"; }
[ "$(property DynamicUser)" = yes ] || fail "the unit has no DynamicUser"
[ "$(property StateDirectory)" = objmem ] || fail "the unit's StateDirectory"
[ "$(property NoNewPrivileges)" = yes ] || fail "the unit's NoNewPrivileges"
[ "$(property ProtectSystem)" = strict ] || fail "the unit's ProtectSystem"
environment_file=$(property EnvironmentFile | sed 's/^-//')
[ -f "$environment_file" ] || fail "no $environment_file"
uid=61184  # the first of systemd's dynamic users
install -d -m 0700 /var/lib/private
install -d -m 0750 -o "$uid" -g "$uid" /var/lib/private/objmem
ln -s private/objmem /var/lib/objmem
if (exec 3<>/dev/tcp/127.0.0.1/50051) 2>/dev/null; then
  fail "127.0.0.1:50051 (the unit's default) is taken"
fi
# /var/lib/private stays 0700 to others; systemd lets the service reach
# its directory through a mount namespace of its own, where
# /var/lib/private is a tmpfs holding only that directory: the same here.
# /var/lib/private is first made a private mount of its own, so that what
# the namespace mounts on it reaches no other namespace (and this works
# where / is no mount point, as in a chroot).
mount --bind /var/lib/private /var/lib/private
mount --make-private /var/lib/private
private_mounted=1
cat >"$dir/run-unit.sh" <<'SH'
#!/bin/bash
set -euo pipefail
unit=$1 uid=$2
property() { sed -n "s/^$1=//p" "$unit"; }
exec 3</var/lib/private/objmem
mount -t tmpfs -o mode=0755 tmpfs /var/lib/private
mkdir /var/lib/private/objmem
# The open directory itself, not its name (now the tmpfs's).
mount --no-canonicalize --bind /proc/self/fd/3 /var/lib/private/objmem
exec 3<&-
cd "$(property WorkingDirectory)"
set -a
# shellcheck disable=SC1090
. "$(property EnvironmentFile | sed 's/^-//')"
set +a
# systemd splits $VAR at white space, as the unquoted shell word does.
exec setpriv --reuid="$uid" --regid="$uid" --clear-groups --no-new-privs \
  env -i PATH=/usr/sbin:/usr/bin OBJMEM_SERVER_OPTS="$OBJMEM_SERVER_OPTS" \
  sh -c "exec $(property ExecStart)"
SH
unshare --mount --propagation unchanged bash "$dir/run-unit.sh" "$unit" "$uid" \
  >"$dir/server.log" 2>&1 &
pid=$!
for _ in $(seq 300); do
  /usr/bin/objmem info --server 127.0.0.1:50051 >"$dir/info" 2>/dev/null && break
  kill -0 "$pid" 2>/dev/null || { cat "$dir/server.log"; fail "the unit's ExecStart exited"; }
  sleep 0.1
done
/usr/bin/objmem info --server 127.0.0.1:50051 || { cat "$dir/server.log"; fail "objmem info"; }
grep -q "^objmem-lab " <<<"$(/usr/bin/objmem-lab --version)" || fail "objmem-lab --version"

# The installed Python package, from anywhere, with no PYTHONPATH.
(cd / && env -u PYTHONPATH /usr/bin/python3 \
  "$source/tests/packaging/teach_and_recognize.py" 127.0.0.1:50051 \
  /usr/lib/python3/dist-packages/objmem) ||
  fail "the Python package against the service"
[ -x /usr/bin/objmem-bridge ] || fail "no /usr/bin/objmem-bridge"
bridge_libs=$(ldd /usr/bin/objmem-bridge)
grep -q 'libroscpp' <<<"$bridge_libs" || fail "objmem-bridge does not load roscpp"
grep -q 'not found' <<<"$bridge_libs" && fail "objmem-bridge misses a library"
# roslaunch finds the installed package and its node as Debian's ROS does.
found=$(env -u ROS_PACKAGE_PATH /usr/bin/python3 -c \
  'import rospkg, roslib.packages; print(rospkg.RosPack().get_path("objmem")); print(roslib.packages.find_node("objmem", "objmem-bridge")[0])') ||
  fail "rospkg does not find the ROS package objmem"
[ "$found" = "$(printf '/usr/share/objmem\n/usr/lib/objmem/objmem-bridge')" ] ||
  fail "the ROS package objmem and its node are at $found"
[ -f /usr/share/objmem/objmem_bridge.launch ] || fail "no objmem_bridge.launch"

kill -TERM "$pid"
status=0
wait "$pid" || status=$?
pid=
[ "$status" = 0 ] || { cat "$dir/server.log"; fail "SIGTERM: exit $status"; }
umount /var/lib/private
private_mounted=
[ -f /var/lib/private/objmem/objmem.db ] || fail "no memory in the state directory"
[ "$(stat -c %u /var/lib/private/objmem/objmem.db)" = "$uid" ] ||
  fail "the memory is not the service user's"

apt-get purge -y -q objmem-server objmem-client objmem-lab python3-objmem objmem-ros >"$dir/purge.log" 2>&1 ||
  { cat "$dir/purge.log"; fail "apt-get purge"; }
snapshot >"$dir/after"
left=$(comm -13 "$dir/before" "$dir/after" | grep -Ev '^/var/lib/(private(/objmem(/.*)?)?|objmem)$' || true)
gone=$(comm -23 "$dir/before" "$dir/after" || true)
[ -z "$left" ] || fail "purging left: $left"
[ -z "$gone" ] || fail "installing and purging removed: $gone"
[ -f /var/lib/private/objmem/objmem.db ] || fail "purging deleted the memory"
echo "ok: installed, served as the unit, purged; the memory stays in /var/lib/objmem"
