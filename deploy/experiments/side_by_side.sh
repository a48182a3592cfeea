#!/usr/bin/env bash
# The side-by-side of docs/PYTHON.md: `dtd3 launch` (the defaults, and plain
# TD3 with the MLP and no teacher) against the single-process PyTorch TD3 of
# tools/single_process_td3.py, with the same wall-clock budget, per scenario
# and seed, one run at a time on the machine.
#   DTD3_BIN=runs/bin/<commit>/dtd3 side_by_side.sh SECONDS "SEEDS" "SCENARIOS" ["ARMS"]
#   e.g. side_by_side.sh 300 "1 2 3" "s1d1 s3d4"
# ARMS (default "dtd3_defaults dtd3_td3 torch_td3"; dtd3_td3_unpaced is
# plain TD3 with the actors unpaced, actor.max_env_steps_per_s=0, so the
# replay server's credits alone hold the update-to-data ratio and the
# learner sets the pace).
# Runs go to runs/side_by_side/<arm>_<scenario>_s<seed>; the dtd3 rows are
# also appended to docs/results/side_by_side/runs.csv by train_eval.sh.
# Then tools/side_by_side_summary.py runs/side_by_side writes the table and
# the plot. Needs python3-torch (deploy/install_deps.sh --bench) and the
# dtd3 Python module (build/python).
set -uo pipefail
cd "$(dirname "$0")/../.."
SECONDS_BUDGET=${1:?seconds}; SEEDS=${2:-"1 2 3"}; SCENARIOS=${3:-"s1d1 s3d4"}
ARMS=${4:-"dtd3_defaults dtd3_td3 torch_td3"}
BIN=${DTD3_BIN:-build/app/dtd3}
export OPENBLAS_NUM_THREADS=1
unset OPENBLAS_CORETYPE  # both sides on OpenBLAS's own kernel choice (docs/BENCHMARKS.md)
export PYTHONPATH=${PYTHONPATH:-$PWD/build/python}
OUT=runs/side_by_side
mkdir -p "$OUT"
for sc in $SCENARIOS; do
  for seed in $SEEDS; do
    for arm in $ARMS; do
      if [ "$arm" = torch_td3 ]; then
        /usr/bin/python3 tools/single_process_td3.py --scenario "$sc" --seconds "$SECONDS_BUDGET" --seed "$seed" \
          --out "$OUT/torch_td3_${sc}_s${seed}"
        continue
      fi
      sets=(--set run.budget_seconds="$SECONDS_BUDGET")
      case $arm in
        dtd3_defaults) ;;
        dtd3_td3) sets+=(--set agent.kind=TD3 --set agent.network=MLP --set actor.teacher_fraction=0) ;;
        dtd3_td3_unpaced) sets+=(--set agent.kind=TD3 --set agent.network=MLP --set actor.teacher_fraction=0
                                 --set actor.max_env_steps_per_s=0) ;;
        *) echo "side_by_side: unknown arm $arm" >&2; exit 2 ;;
      esac
      DTD3_BIN=$BIN RESULTS_CSV=docs/results/side_by_side/runs.csv \
        deploy/experiments/train_eval.sh "sbs_${arm}_${sc}_s${seed}" "$sc" "$seed" 100000000 "${sets[@]}"
      rm -rf "$OUT/${arm}_${sc}_s${seed}"
      mv "runs/train/sbs_${arm}_${sc}_s${seed}" "$OUT/${arm}_${sc}_s${seed}"
    done
  done
done
