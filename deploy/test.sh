#!/usr/bin/env bash
# Every test on a fresh Debian 12 machine, as root: install, build, and run
# each test once, in the build where it checks the most. The Release build
# (g++ -O3, what ships) runs the suites that drive its binaries from
# outside (deploy/sanitize.sh names them) and the checks of its values
# (tests/CMakeLists.txt, SHIPPED and SHIPPED_CHECKS); the AddressSanitizer +
# UndefinedBehaviorSanitizer build (clang) runs the rooms' unit suites; then
# a short pass of each libFuzzer target. Both compilers compile the whole
# product; the unit suites' own sources compile in the sanitizer build
# (BENCHMARKS.md, "Issue 42: the cold CI run, each test once").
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
# Each phase's start, in seconds from this script's, so that a cold run's
# log says where its time went.
phase() { echo "deploy/test.sh: ${SECONDS} s: $*"; }
phase "installing the build's packages"
# What the Release build needs first; the rest of the packages (the browser,
# ROS, PostgreSQL, clang, lintian...), which only the tests and the
# sanitizer build use, download and unpack beside that build, so that apt's
# network and disk time overlap the compiler's CPU.
bash deploy/install-deps.sh build
install_log=$(mktemp)
bash deploy/install-deps.sh all >"$install_log" 2>&1 &
installing=$!
# A failed build still waits for apt, so that a rerun finds dpkg's lock free.
phase "building the Release build (the other packages installing beside it)"
bash deploy/build.sh shipped || { wait "$installing" || true; exit 1; }
phase "the Release build is built"
installed=0
wait "$installing" || installed=$?
cat "$install_log"
rm -f "$install_log"
[ "$installed" = 0 ] || { echo "deploy/install-deps.sh all failed" >&2; exit 1; }
# The Release pass's suites mostly wait (on servers, PostgreSQL's fsyncs,
# the network faults' delays, apt in the packages' test, the browser): the
# sanitizer build compiles beside them at the lowest priority, taking the
# cores they leave idle and yielding them whenever a test wants one
# (BENCHMARKS.md, "Issue 42: the cold CI run, each test once").
sanitizer_log=$(mktemp)
phase "the Release tests (the sanitizer build compiling beside them)"
nice -n 19 bash deploy/sanitize.sh asan build >"$sanitizer_log" 2>&1 &
building=$!
released=0
(cd build && ctest --output-on-failure --parallel "$(nproc)" --timeout 900) ||
  released=$?
phase "the Release tests are done"
built=0
wait "$building" || built=$?
phase "the sanitizer build is built"
cat "$sanitizer_log"
rm -f "$sanitizer_log"
[ "$released" = 0 ] || { echo "the Release pass's tests failed" >&2; exit 1; }
[ "$built" = 0 ] || { echo "deploy/sanitize.sh asan build failed" >&2; exit 1; }
phase "the sanitizer tests"
bash deploy/sanitize.sh asan test
phase "the fuzzers"
bash deploy/fuzz.sh "${OBJMEM_FUZZ_SECONDS:-30}"
phase "done"
