#!/usr/bin/env bash
# Times the README's two commands on a fresh Debian 12 machine, as a new user
# meets them: a bookworm root filesystem made by debootstrap (minbase, plus
# git to clone with) in DIR, this checkout's HEAD cloned into it, ../shared
# bound read-only beside the clone, and the command run there as root.
#   tests/benchmarks/fresh_machine.sh main DIR   deploy/main.sh until the
#       server answers `objmem info`; prints its seconds, apt's among them
#   tests/benchmarks/fresh_machine.sh test DIR   .ci/run (deploy/test.sh with
#       every component required), CCACHE_DISABLE=1; prints its seconds
# DIR must not exist (it is made, and removed at the end). Needs root,
# debootstrap and Debian's mirror. The chroot shares this machine's kernel,
# network (loopback only is used) and cores: run it on a quiet machine. Its
# policy-rc.d keeps packages' services (PostgreSQL's cluster) from starting,
# as a container's does; the tests start their own.
set -euo pipefail
mode=${1:?usage: fresh_machine.sh main|test DIR}
root=$(realpath -m "${2:?usage: fresh_machine.sh main|test DIR}")
here=$(cd "$(dirname "$0")/../.." && pwd)
shared=$(cd "$here/../shared" && pwd)
[ ! -e "$root" ] || { echo "$root exists; give a new folder" >&2; exit 2; }

mounts=()
cleanup() {
  # Every process whose root is the chroot (a server, a test's PostgreSQL).
  for p in /proc/[0-9]*; do
    [ "$(readlink "$p/root" 2>/dev/null)" = "$root" ] && kill -9 "${p#/proc/}" 2>/dev/null
  done
  sleep 1
  for ((i = ${#mounts[@]} - 1; i >= 0; i--)); do umount -l "${mounts[i]}" || true; done
  rm -rf --one-file-system "$root"
}
trap cleanup EXIT
bind() {  # bind SOURCE TARGET [ro]
  mkdir -p "$2"
  mount --bind "$1" "$2"
  mounts+=("$2")
  [ "${3:-}" != ro ] || mount -o remount,bind,ro "$2"
}

start=$SECONDS
debootstrap --variant=minbase --include=git,ca-certificates bookworm "$root" \
  http://deb.debian.org/debian >"$root.debootstrap.log" 2>&1
echo "debootstrap: $((SECONDS - start)) s (not counted)"
cp /etc/resolv.conf /etc/hosts "$root/etc/"
cat >"$root/etc/apt/sources.list" <<'EOF'
deb http://deb.debian.org/debian bookworm main
deb http://deb.debian.org/debian bookworm-updates main
deb http://deb.debian.org/debian-security bookworm-security main
EOF
printf '#!/bin/sh\nexit 101\n' >"$root/usr/sbin/policy-rc.d"
chmod +x "$root/usr/sbin/policy-rc.d"
mount -t proc proc "$root/proc" && mounts+=("$root/proc")
mount -t sysfs sys "$root/sys" && mounts+=("$root/sys")
bind /dev "$root/dev"
mount -t devpts devpts "$root/dev/pts" -o newinstance,ptmxmode=0666 && mounts+=("$root/dev/pts")
mount -t tmpfs shm "$root/dev/shm" && mounts+=("$root/dev/shm")
bind "$shared" "$root/work/shared" ro
git clone -q "$here" "$root/work/main"
in_root() { chroot "$root" env -i HOME=/root PATH=/usr/sbin:/usr/bin:/sbin:/bin LANG=C.UTF-8 "$@"; }

case "$mode" in
  main)
    log=$root.main.log
    start=$SECONDS
    in_root bash -c 'cd /work/main && bash deploy/main.sh' >"$log" 2>&1 &
    job=$!
    # The build folder appears when the packages are in: that splits the
    # time into apt's and the build's.
    apt=
    until [ -x "$root/work/main/build/client/objmem" ] &&
      in_root timeout 10 /work/main/build/client/objmem info >/dev/null 2>&1; do
      kill -0 "$job" 2>/dev/null || { echo "deploy/main.sh ended early; see $log" >&2; exit 1; }
      [ -n "$apt" ] || [ ! -e "$root/work/main/build" ] || apt=$((SECONDS - start))
      sleep 1
    done
    total=$((SECONDS - start))
    grep -E '^(Need to get|[0-9]+ upgraded)' "$log" || true
    echo "deploy/main.sh to serving: $total s (apt ${apt:-?} s, then build and start)"
    ;;
  test)
    log=$root.test.log
    start=$SECONDS
    rc=0
    in_root env CI=true CCACHE_DISABLE=1 bash -c 'cd /work/main && bash .ci/run' >"$log" 2>&1 || rc=$?
    echo ".ci/run: rc $rc in $((SECONDS - start)) s (log: $log)"
    exit "$rc"
    ;;
  *) echo "usage: fresh_machine.sh main|test DIR" >&2; exit 2 ;;
esac
