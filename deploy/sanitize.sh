#!/usr/bin/env bash
# The unit tests under AddressSanitizer + UndefinedBehaviorSanitizer
# (-DDTD3_SANITIZE=ON, build dir build-asan). Fails on any test failure,
# memory error, leak or undefined behaviour (UBSan reports abort).
#
#   bash deploy/sanitize.sh                 gcc (the default compiler)
#   CXX=clang++ bash deploy/sanitize.sh     clang
#
# Leaves out the tests labelled `multiprocess` (clusters of dtd3 processes,
# learning runs: minutes each without sanitizers); everything else runs,
# including the tests that start a single dtd3 process (cli_test,
# plot_cli_test). Environment: BUILD_DIR (build-asan), SANITIZE_JOBS
# (nproc), CTEST_ARGS (extra ctest arguments, e.g. "-R Replay").
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD_DIR=${BUILD_DIR:-build-asan}
JOBS=${SANITIZE_JOBS:-$(nproc)}
export CCACHE_NOHASHDIR=${CCACHE_NOHASHDIR:-true} CCACHE_BASEDIR=${CCACHE_BASEDIR:-$PWD}
compiler=()
[ -n "${CXX:-}" ] && compiler=(-DCMAKE_CXX_COMPILER="$CXX")
cmake -S . -B "$BUILD_DIR" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DDTD3_SANITIZE=ON "${compiler[@]}" >/dev/null
# LSan at the exit of gtest_discover_tests' listing run would fail the build
# on a library's leak; the tests themselves run with leak detection on.
ASAN_OPTIONS=detect_leaks=0 cmake --build "$BUILD_DIR" -j "$JOBS"
# new_delete_type_mismatch=0: Debian's Fast DDS 2.9 deletes its statistics
# reader (eprosima::fastdds::statistics::StatisticsReaderImpl) through
# RTPSReader with the base class's size, which every DDS test reports when a
# reader is deleted; glibc's free does not use the size. The check is
# global, so a mismatch of our own would be missed too (none was seen with
# it on, in the tests that create no DDS reader). Leaks that system
# libraries keep by design: deploy/lsan.supp.
export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=1:detect_stack_use_after_return=0:new_delete_type_mismatch=0}
export LSAN_OPTIONS=${LSAN_OPTIONS:-suppressions=$PWD/deploy/lsan.supp}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
export OPENBLAS_NUM_THREADS=1
# Sanitized code runs 2-5x slower: with DTD3_SANITIZE every test has 3x
# its usual timeout (CMakeLists.txt, dtd3_test).
# shellcheck disable=SC2086
ctest --test-dir "$BUILD_DIR" --output-on-failure -j "$JOBS" -LE multiprocess ${CTEST_ARGS:-}
