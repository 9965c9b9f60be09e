#!/usr/bin/env bash
# Issue 42 §5: what a binary costs a machine to install. The Debian packages
# its shared libraries come from, their
# dependency closure (Depends and Pre-Depends only), and the closure's
# installed size. Usage: package_closure.sh BINARY
set -uo pipefail
binary=$1
pkgs=$(ldd "$binary" | awk '/=>/ {print $3}' | xargs -r -n1 sh -c 'dpkg -S "$0" 2>/dev/null || dpkg -S "$(realpath "$0")" 2>/dev/null || true' | cut -d: -f1 | sort -u)
closure=$(apt-cache depends --recurse --no-recommends --no-suggests --no-conflicts --no-breaks --no-replaces --no-enhances $pkgs 2>/dev/null | grep -v "^ " | grep -v "^<" | sed "s/:any$//" | sort -u || true)
n=$(wc -l <<<"$closure")
kb=$(dpkg-query -W -f='${Installed-Size}\n' $closure 2>/dev/null | awk '{s+=$1} END {print s}' || true)
echo "$binary: $(ldd "$binary" | wc -l) libraries from $(wc -w <<<"$pkgs") packages; closure $n packages, $((kb/1024)) MiB installed"
