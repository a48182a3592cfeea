#!/usr/bin/env bash
# Builds the libFuzzer targets (clang, ASan + UBSan; build dir build-fuzz)
# and the thread_safety target (the libraries with annotated locking, under
# -Werror=thread-safety), then runs each fuzz target for a bounded time
# from its seed corpus. Fails (non-zero) on any crash, leak, sanitizer
# report, broken contract or unguarded access; what was found is kept
# under the scratch directory (docs/FUZZING.md, "Reproducing").
#
#   bash deploy/fuzz.sh                       every target, 30 s each
#   bash deploy/fuzz.sh --seconds 600         a longer run
#   bash deploy/fuzz.sh --target fuzz_config  one target (repeatable)
#   bash deploy/fuzz.sh --no-build            use build-fuzz as it is
#
# Environment: BUILD_DIR (build-fuzz), FUZZ_WORK (a fresh mktemp -d; the
# seed corpus is copied there, so tests/fuzz/corpus is never written),
# FUZZ_JOBS (build parallelism, nproc).
set -euo pipefail
cd "$(dirname "$0")/.."

SECONDS_PER_TARGET=30
TARGETS=()
BUILD=1
while [ $# -gt 0 ]; do
  case "$1" in
    --seconds) SECONDS_PER_TARGET=$2; shift 2 ;;
    --target) TARGETS+=("$2"); shift 2 ;;
    --no-build) BUILD=0; shift ;;
    -h|--help) sed -n '2,16p' "$0"; exit 0 ;;
    *) echo "fuzz.sh: unknown argument '$1' (see --help)" >&2; exit 2 ;;
  esac
done
ALL_TARGETS=(fuzz_config fuzz_transition_batch fuzz_sample_request fuzz_priority_update fuzz_weights
             fuzz_episode_report fuzz_insert_credit fuzz_status fuzz_snapshot fuzz_checkpoint)
[ ${#TARGETS[@]} -eq 0 ] && TARGETS=("${ALL_TARGETS[@]}")

BUILD_DIR=${BUILD_DIR:-build-fuzz}
if [ "$BUILD" = 1 ]; then
  export CCACHE_NOHASHDIR=${CCACHE_NOHASHDIR:-true} CCACHE_BASEDIR=${CCACHE_BASEDIR:-$PWD}
  cmake -S . -B "$BUILD_DIR" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_COMPILER=clang++ -DDTD3_FUZZ=ON >/dev/null
  # thread_safety: the libraries with annotated locking, under clang's
  # -Werror=thread-safety (tests/fuzz/CMakeLists.txt).
  cmake --build "$BUILD_DIR" -j "${FUZZ_JOBS:-$(nproc)}" --target "${TARGETS[@]}" thread_safety
fi

WORK=${FUZZ_WORK:-$(mktemp -d /tmp/dtd3-fuzz.XXXXXX)}
mkdir -p "$WORK"
# Leaks fail the run; UBSan reports are fatal (-fno-sanitize-recover) and
# come with a stack.
export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=1:symbolize=1}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
export OPENBLAS_NUM_THREADS=1 OMP_NUM_THREADS=1
# The snapshot and checkpoint targets write their input to a scratch file
# per run: on tmpfs that is 3x faster than on disk.
if [ -z "${TMPDIR:-}" ] && [ -d /dev/shm ] && [ -w /dev/shm ]; then export TMPDIR=/dev/shm; fi

failed=()
printf '%-24s %10s %8s %8s %8s  %s\n' target execs exec/s cov ft result
for t in "${TARGETS[@]}"; do
  exe="$BUILD_DIR/tests/fuzz/$t"
  [ -x "$exe" ] || { echo "fuzz.sh: $exe not built" >&2; exit 2; }
  corpus="$WORK/$t/corpus"
  artifacts="$WORK/$t/artifacts/"
  mkdir -p "$corpus" "$artifacts"
  cp -r tests/fuzz/corpus/"$t"/. "$corpus"/
  dict=()
  [ "$t" = fuzz_config ] && dict=(-dict=tests/fuzz/config.dict)
  log="$WORK/$t/fuzz.log"
  rc=0
  "$exe" -max_total_time="$SECONDS_PER_TARGET" -detect_leaks=1 -rss_limit_mb=2048 -timeout=10 \
    -print_final_stats=1 -artifact_prefix="$artifacts" "${dict[@]}" "$corpus" >"$log" 2>&1 || rc=$?
  last=$(grep -E '^#[0-9]+' "$log" | tail -1 || true)
  execs=$(sed -nE 's/^stat::number_of_executed_units: *([0-9]+)/\1/p' "$log")
  eps=$(sed -nE 's/^stat::average_exec_per_sec: *([0-9]+)/\1/p' "$log")
  cov=$(sed -nE 's/.* cov: ([0-9]+).*/\1/p' <<<"$last")
  ft=$(sed -nE 's/.* ft: ([0-9]+).*/\1/p' <<<"$last")
  if [ "$rc" -ne 0 ] || ls "$artifacts" | grep -q .; then
    failed+=("$t")
    printf '%-24s %10s %8s %8s %8s  %s\n' "$t" "${execs:-?}" "${eps:-?}" "${cov:-?}" "${ft:-?}" "FAILED (exit $rc)"
    grep -E 'ERROR|SUMMARY|contract|Test unit written' "$log" | head -5 | sed 's/^/    /'
    echo "    log: $log; artifacts: $artifacts"
  else
    printf '%-24s %10s %8s %8s %8s  %s\n' "$t" "${execs:-?}" "${eps:-?}" "${cov:-?}" "${ft:-?}" ok
  fi
done
echo "fuzz.sh: ${#TARGETS[@]} targets, ${SECONDS_PER_TARGET} s each; logs and corpora in $WORK"
if [ ${#failed[@]} -gt 0 ]; then
  echo "fuzz.sh: FAILED: ${failed[*]}" >&2
  exit 1
fi
