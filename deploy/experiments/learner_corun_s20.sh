#!/usr/bin/env bash
# Session 20: does the learner's update slow down when the other core is
# busy, whatever runs there? `dtd3 bench learner` (the defaults' network,
# obs 72, batch 64, 3 repetitions) pinned to the last CPU, in one sitting:
#   alone   the other CPU idle
#   spin    a shell busy loop on the first CPU (no memory traffic)
#   stream  dd copying 64 MB blocks /dev/zero -> /dev/null on the first CPU
#           (memory bandwidth and cache)
# Prints one line per case: the mean updates/s and the sgemm GFLOP/s.
#   DTD3_BIN=runs/bin/<commit>/dtd3 learner_corun_s20.sh [ROUNDS]
set -uo pipefail
cd "$(dirname "$0")/../.."
BIN=${DTD3_BIN:-build/app/dtd3}
ROUNDS=${1:-2}
unset OPENBLAS_CORETYPE
export OPENBLAS_NUM_THREADS=1
last=$(($(nproc) - 1))
bench() {
  taskset -c "$last" "$BIN" bench learner --kinds dynamic_td3_set_encoder --obs 72 --batch 64 --repetitions 3 \
    --reference-script /nonexistent 2>/dev/null | python3 -c '
import json, sys
r, g = [], []
for l in sys.stdin:
    d = json.loads(l)
    if d["metric"] == "updates_per_s" and "agent" in d: r.append(d["value"])
    if d["metric"] == "sgemm_gflops": g.append(d["value"])
print("%.1f updates/s, sgemm %.1f GFLOP/s" % (sum(r) / len(r), sum(g) / len(g)))'
}
for round in $(seq 1 "$ROUNDS"); do
  for c in alone spin stream; do
    load=""
    case "$c" in
      spin) taskset -c 0 sh -c 'while :; do :; done' & load=$! ;;
      stream) taskset -c 0 sh -c 'while :; do dd if=/dev/zero of=/dev/null bs=64M count=64 2>/dev/null; done' & load=$! ;;
    esac
    echo "round $round $c: $(bench)"
    [ -n "$load" ] && { kill "$load"; wait "$load" 2>/dev/null; }
  done
done
