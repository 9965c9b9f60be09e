#!/usr/bin/env bash
# Builds the test suite under sanitizers and runs it; any report fails.
#   deploy/sanitize.sh asan   AddressSanitizer + UndefinedBehaviorSanitizer
#                             (with LeakSanitizer), every test but the source
#                             checks and the suites driven from outside
#                             (see below), in build-asan;
#                             built with clang and libFuzzer's coverage, so
#                             the same build holds the fuzz targets
#                             (deploy/fuzz.sh runs them)
#   deploy/sanitize.sh tsan   ThreadSanitizer, in build-tsan, every test
#                             but the gRPC ones (see below)
# A second word does one half: `build` (configure and build only) or `test`
# (run what the last build made); without it, both.
# Expects the packages of deploy/install-deps.sh.
set -euo pipefail
cd "$(dirname "$0")/.."
kind=${1:-}
step=${2:-all}
case "$step" in
  all|build|test) ;;
  *) echo "usage: deploy/sanitize.sh asan|tsan [build|test]" >&2; exit 2 ;;
esac
case "$kind" in
  # -O1, as AddressSanitizer's documentation advises: it compiles faster
  # than -O2 and finds the same errors (BENCHMARKS.md, "Issue 22: CI time");
  # line tables only, which is all a sanitizer's report uses (file and line
  # of each frame), at a fraction of full debug information's cost.
  asan) configure=(-DOBJMEM_FUZZ=ON "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=-O1 -gline-tables-only -DNDEBUG"
                   "-DCMAKE_C_FLAGS_RELWITHDEBINFO=-O1 -gline-tables-only -DNDEBUG")
        export CC=clang-14 CXX=clang++-14 ;;
  tsan) configure=(-DOBJMEM_SANITIZE=thread) ;;
  *) echo "usage: deploy/sanitize.sh asan|tsan [build|test]" >&2; exit 2 ;;
esac
dir=build-$kind
# Set before the build too: it runs each test binary to list its tests.
export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1:strict_string_checks=1
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
export TSAN_OPTIONS="halt_on_error=1:second_deadlock_stack=1:suppressions=$PWD/tests/tsan.supp"
generator=()
[ -f "$dir/CMakeCache.txt" ] || generator=(-G Ninja)
# Neither builds the suites that drive objmem-server from outside
# (OBJMEM_BUILD_OUTSIDE_SUITES: the browser, ROS, Python client and packaging
# tests, the replicas over one PostgreSQL, the network faults, the kill -9
# storm). What they reach inside the server is reached under the sanitizers
# by the C++ suites too (http_api_test, the server and process tests,
# write_pipeline_test and memory_store_test over PostgreSQL,
# correct_forwarder_test), and the packaging tests check what is installed
# and where, not the code: they run in the Release pass.
if [ "$step" != test ]; then
  cmake -S . -B "$dir" "${generator[@]}" -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    "${configure[@]}" -DOBJMEM_BUILD_BENCHMARKS=OFF \
    -DOBJMEM_BUILD_OUTSIDE_SUITES=OFF -DOBJMEM_BUILD_UNIT_SUITES=ON \
    -DOBJMEM_WERROR="${OBJMEM_WERROR:-OFF}"
  cmake --build "$dir" --parallel "$(nproc)"
fi
[ "$step" != build ] || exit 0
filter=()
if [ "$kind" = asan ]; then
  # Checks of the source (format, layers) do not depend on the build. The
  # HSV histograms' checks of the 256³ colours (the centred, uniform and
  # noise-floor models) are checks of values, not of memory: the same code
  # runs under ASan in the other colour tests, and over the whole cube the
  # centred one took four minutes here (3 s in Release). The search's reruns
  # on the lower SIMD levels test the same code but for the kernels, whose
  # every level quantized_l1_index_test runs under ASan (a minute of the
  # ASan pass, for nothing more).
  # The same holds for the other checks of values at scale the shipped
  # build's pass runs (tests/CMakeLists.txt, SHIPPED_CHECKS): every metric's
  # ball search against a full scan, batches against single searches, 100
  # scenes evaluated, touching objects split over rendered scenes, every
  # tracking scenario measured, the same frames tracked beside a memory
  # taught from scenes.
  filter=(-E '^(clang_format|shell_pipelines|layers_test|ColorModelTest\.HsvHistogramCellsMatchTheirDefinitionAcrossTheCube|(UniformHistogram|NoiseFloorHistogram)Test\.HsvCellsMatchTheirDefinitionOverTheCube|memory_search_test_(sse2|portable)|MemorySearchTest\.(BallsAnswerAsAFullScanForEveryMetric|BatchesAreExact)|EvaluateCommandTest\.(ScenesFindAndRecognizeTheObjectsOnTheTable|ReviewedAnswersFromTheQueueAreWorthMoreThanRandom)|SceneEvaluationTest\.SplitTouchingFindsTouchingObjectsApart|TrackingEvaluationTest\.(EveryScenarioIsTrackedAndMeasured|AMemoryTaughtFromScenesTracksTheSameFrames))$')
fi
if [ "$kind" = tsan ]; then
  # gRPC, Abseil and SQLite come from Debian uninstrumented: TSan cannot see
  # their synchronization, so it would report the hand-offs between gRPC's
  # threads as races. The recognition core and storage use std::mutex,
  # std::thread and atomics only, which TSan sees in full.
  filter=(-E '^(ObjmemServerTest|ReviewTest|ServerProcessTest|ServerMetricsTest|AuthTest|BackupTest|StorageFaultsTest|HttpApiTest|CorrectForwarderTest|CorrectForwarderAloneTest|JsonApiTest|teach_and_recognize_example)')
fi
cd "$dir"
# One test more than cores under ASan: its suites wait on their servers,
# PostgreSQL and the disk about a tenth of the time (1.86 of 2 cores busy
# at 3 at once, BENCHMARKS.md, "The cold CI run after issue 45 §1").
jobs=$(nproc)
[ "$kind" != asan ] || jobs=$((jobs + 1))
ctest --output-on-failure --parallel "$jobs" --timeout 1800 "${filter[@]}"
