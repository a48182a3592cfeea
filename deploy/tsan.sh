#!/usr/bin/env bash
# The in-process tests under ThreadSanitizer (-DDTD3_TSAN=ON, build dir
# build-tsan): the three services run in one process over real DDS
# (replay_service_test, learner_service_test, actor_service_test, and all
# three together training in service_cluster_test), with the
# endpoints, metrics server and replay core tests beside them. Fails on any
# test failure or data race (halt_on_error).
#
#   bash deploy/tsan.sh
#
# Leaves out the multi-process tests (their dtd3 processes are a separate
# build) and the LibTorch-only unit tests: LibTorch and its OpenMP runtime
# are not built with TSan, and what they do inside is suppressed in
# deploy/tsan.supp (each entry says why). Environment: BUILD_DIR
# (build-tsan), TSAN_JOBS (nproc), CTEST_ARGS (extra ctest arguments).
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD_DIR=${BUILD_DIR:-build-tsan}
JOBS=${TSAN_JOBS:-$(nproc)}
export CCACHE_NOHASHDIR=${CCACHE_NOHASHDIR:-true} CCACHE_BASEDIR=${CCACHE_BASEDIR:-$PWD}
TARGETS=(replay_service_test learner_service_test actor_service_test service_cluster_test learner_checkpoint_test
  endpoints_test source_pin_test
  writer_sequence_test shm_sweep_test metrics_server_test jsonl_file_test replay_table_test
  replay_rate_limiter_test replay_snapshot_test replay_sum_tree_test replay_selectors_test
  replay_sequence_tracker_test replay_sender_registry_test insert_credit_gate_test)
cmake -S . -B "$BUILD_DIR" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DDTD3_TSAN=ON >/dev/null
cmake --build "$BUILD_DIR" -j "$JOBS" --target "${TARGETS[@]}"
export TSAN_OPTIONS=${TSAN_OPTIONS:-halt_on_error=1:second_deadlock_stack=1:ignore_noninstrumented_modules=1:suppressions=$PWD/deploy/tsan.supp}
export OPENBLAS_NUM_THREADS=1
# The binaries not built here are listed by ctest as <target>_NOT_BUILT.
# shellcheck disable=SC2086
ctest --test-dir "$BUILD_DIR" --output-on-failure -j "$JOBS" -LE multiprocess -E _NOT_BUILT ${CTEST_ARGS:-}
