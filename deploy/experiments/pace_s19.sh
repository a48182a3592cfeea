#!/usr/bin/env bash
# Session 19: does the actors' pace cap (actor.max_env_steps_per_s, default
# 200) cost training speed, and does dropping it (0: the replay server's
# insert credits alone hold samples per insert) change learning per update?
# s1d1, seeds 1-3, the defaults against --set actor.max_env_steps_per_s=0,
# one run at a time on the otherwise idle machine (wall-clock matters
# here), BUDGET updates each (default 80,000). Every run's row goes to
# docs/results/runs.csv (train_eval.sh); the wall-clock to a windowed
# training success of 0.9 and the learner's time breakdown to
# docs/results/pace_s19.csv (time_to_success.py).
#   DTD3_BIN=runs/bin/dtd3_<commit> DTD3_COMMIT=<commit> pace_s19.sh [BUDGET] [SEEDS]
set -euo pipefail
cd "$(dirname "$0")/../.."
BUDGET=${1:-80000}
SEEDS=${2:-"1 2 3"}
OUT=docs/results/pace_s19.csv
for seed in $SEEDS; do
  for variant in paced unpaced; do
    name="P19_${variant}_s1d1_${seed}"
    sets=()
    [ "$variant" = unpaced ] && sets=(--set actor.max_env_steps_per_s=0)
    bash deploy/experiments/train_eval.sh "$name" s1d1 "$seed" "$BUDGET" "${sets[@]}"
    row=$(python3 deploy/experiments/time_to_success.py "runs/train/$name" --csv | tail -1)
    [ -f "$OUT" ] || echo "variant,seed,budget_updates,commit,$(python3 deploy/experiments/time_to_success.py "runs/train/$name" --csv | head -1)" > "$OUT"
    echo "$variant,$seed,$BUDGET,${DTD3_COMMIT:-$(git rev-parse --short HEAD)},$row" >> "$OUT"
  done
done
