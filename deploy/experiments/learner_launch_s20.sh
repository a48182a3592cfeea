#!/usr/bin/env bash
# Session 20: the learner's rate inside `dtd3 launch` against `dtd3 bench
# learner` for the same network and batch (the defaults' Dynamic-TD3 with
# the set encoder, obs 72, batch 64), and the wall-clock to a windowed
# training success of 0.9 on s1d1, for launch variants:
#   default   the defaults
#   pin       launch --pin-learner (the learner alone on one CPU)
#   rif8      --set learner.requests_in_flight=8 (deeper sample prefetch)
#   pin_rif8  both
#   rif4      --set learner.requests_in_flight=4 (the default before it
#             became 8, commit after a38624a)
# Per variant and seed, one after the other on the otherwise idle machine:
# `dtd3 bench learner` (3 repetitions, 1 thread) right before the run, then
# train_eval.sh (its row goes to docs/results/runs.csv), then one row in
# docs/results/learner_launch_s20.csv: the bench's mean, the launch's mean
# and median updates/s, their ratio (median / bench), the seconds to 0.9
# and the learner's time breakdown (time_to_success.py).
# OpenBLAS picks its kernels from the CPU (OPENBLAS_CORETYPE unset; the
# shell here sets it to Haswell: docs/BENCHMARKS.md); the kernels used are
# in the row.
#   DTD3_BIN=runs/bin/<commit>/dtd3 DTD3_COMMIT=<commit> learner_launch_s20.sh [BUDGET] [SEEDS] [VARIANTS]
set -uo pipefail
cd "$(dirname "$0")/../.."
BUDGET=${1:-40000}
SEEDS=${2:-"1"}
VARIANTS=${3:-"default pin rif8 pin_rif8"}
BIN=${DTD3_BIN:-build/app/dtd3}
COMMIT=${DTD3_COMMIT:-$(git rev-parse --short HEAD)}
OUT=docs/results/learner_launch_s20.csv
# The bench's batches labelled by the teacher as a launched run's are
# (actor.teacher_fraction 1 by default): 1 is the same update; the first
# rows of the CSV (commit a38624a) were measured with 0, before the bench
# could label its batch.
TEACHER=${TEACHER:-1}
unset OPENBLAS_CORETYPE
export OPENBLAS_NUM_THREADS=1
[ -f "$OUT" ] || echo "variant,seed,budget_updates,commit,blas_core,bench_updates_per_s,launch_median_updates_per_s,launch_mean_updates_per_s,ratio,seconds_to_0.9,updates_at_0.9,time_update,time_wait_samples,time_send_priorities,time_publish,time_other,run,bench_teacher_fraction" > "$OUT"
for seed in $SEEDS; do
  for variant in $VARIANTS; do
    name="L20_${variant}_s1d1_${seed}"
    launch_args=""; sets=()
    case "$variant" in
      default) ;;
      pin) launch_args="--pin-learner" ;;
      rif8) sets=(--set learner.requests_in_flight=8) ;;
      pin_rif8) launch_args="--pin-learner"; sets=(--set learner.requests_in_flight=8) ;;
      rif4) sets=(--set learner.requests_in_flight=4) ;;
      *) echo "learner_launch_s20: unknown variant '$variant'" >&2; exit 2 ;;
    esac
    bench=$("$BIN" bench learner --kinds dynamic_td3_set_encoder --obs 72 --batch 64 --repetitions 3 \
      --teacher-fraction "$TEACHER" 2>/dev/null |
      python3 -c '
import json, sys
rates, core = [], ""
for l in sys.stdin:
    d = json.loads(l)
    if d["metric"] == "updates_per_s" and d.get("agent") == "dynamic_td3_set_encoder": rates.append(d["value"])
    if d["metric"] == "sgemm_gflops": core = d.get("blas_core", "")
print("%.1f,%s" % (sum(rates) / len(rates) if rates else 0, core.split(" ")[0]))')
    LAUNCH_ARGS="$launch_args" bash deploy/experiments/train_eval.sh "$name" s1d1 "$seed" "$BUDGET" "${sets[@]}"
    python3 - "$OUT" "$variant" "$seed" "$BUDGET" "$COMMIT" "$bench" "runs/train/$name" "$TEACHER" <<'PY'
import json, subprocess, sys
out, variant, seed, budget, commit, bench, run, teacher = sys.argv[1:]
bench_rate, core = bench.split(",")
r = json.loads(subprocess.check_output(["python3", "deploy/experiments/time_to_success.py", run]).decode().strip())
ratio = r["median_updates_per_s"] / float(bench_rate) if float(bench_rate) > 0 else 0
row = [variant, seed, budget, commit, core, bench_rate, r["median_updates_per_s"], r["mean_updates_per_s"],
       "%.3f" % ratio, r["seconds_to_threshold"] or "", r["updates_at_threshold"] or "",
       r.get("time_update", ""), r.get("time_wait_samples", ""), r.get("time_send_priorities", ""),
       r.get("time_publish", ""), r.get("time_other", ""), run, teacher]
open(out, "a").write(",".join(map(str, row)) + "\n")
print(",".join(map(str, row)))
PY
  done
done
