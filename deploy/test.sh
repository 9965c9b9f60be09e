#!/usr/bin/env bash
# Every test on a fresh Debian 12 machine, as root: install, build, run the
# suite; then the suite again under AddressSanitizer + UndefinedBehavior-
# Sanitizer (all but the suites deploy/sanitize.sh names, which drive the
# server from outside), and a short pass of each libFuzzer target.
# Tests that need the full dataset (../shared/datasets/restaurant, or
# $OBJMEM_DATASET) report SKIPPED without it, unless OBJMEM_REQUIRE_DATASET=1;
# tests that start PostgreSQL 15 likewise, unless OBJMEM_REQUIRE_POSTGRES=1,
# the console's test in headless Chromium, unless OBJMEM_REQUIRE_BROWSER=1,
# the ROS bridge's test with a real ROS master, unless OBJMEM_REQUIRE_ROS=1,
# the metrics' promtool lint, unless OBJMEM_REQUIRE_PROMTOOL=1,
# and the Debian packages' install-and-purge test when not root, unless
# OBJMEM_REQUIRE_PACKAGES=1.
# Both compilers' builds (g++ Release, clang sanitizers) treat every warning
# as an error here.
set -euo pipefail
cd "$(dirname "$0")/.."
export OBJMEM_WERROR=ON
bash deploy/install-deps.sh
bash deploy/build.sh
# The sanitizer build compiles while the Release suite runs, at the lowest
# CPU priority: the suite spends much of its time waiting (for servers to
# start, for PostgreSQL, for the browser), and a test that wants a core
# takes it back from the compiler at once. Its output is shown once the
# suite is done.
asan_log=$(mktemp)
nice -n 19 bash deploy/sanitize.sh asan build >"$asan_log" 2>&1 &
asan_build=$!
release=0
(cd build && ctest --output-on-failure --parallel "$(nproc)" --timeout 900) || release=$?
built=0
wait "$asan_build" || built=$?
cat "$asan_log"
rm -f "$asan_log"
[ "$release" -eq 0 ] || { echo "the Release suite failed" >&2; exit "$release"; }
[ "$built" -eq 0 ] || { echo "the sanitizer build failed" >&2; exit "$built"; }
bash deploy/sanitize.sh asan test
bash deploy/fuzz.sh "${OBJMEM_FUZZ_SECONDS:-30}"
