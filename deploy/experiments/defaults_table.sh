#!/usr/bin/env bash
# The defaults' result table: the default agent (no --set but the seeds and
# the budget) on each paper scenario and seed, one train_eval.sh run each.
#
#   deploy/experiments/defaults_table.sh [--budget N] [--seeds "1 2 3"] [--scenarios "s1d1 ..."] [-- --set ...]
#
# Every run's full row goes to docs/results/runs.csv; the short row
# (agent,scenario,seed,budget_updates,commit,success,collision,mean_cost,
# cost_limit,run,note) to ${TABLE_CSV:-docs/results/dynamic_td3_defaults.csv}.
# Runs are sequential; start two of these with disjoint scenarios to use
# both cores.
set -euo pipefail
cd "$(dirname "$0")/../.."
BUDGET=150000; SEEDS="1 2 3"; SCENARIOS="s1d1 s3d2 s3d3 s3d4 s3d5"; EXTRA=()
while [ $# -gt 0 ]; do
  case "$1" in
    --budget) BUDGET=$2; shift 2 ;;
    --seeds) SEEDS=$2; shift 2 ;;
    --scenarios) SCENARIOS=$2; shift 2 ;;
    --) shift; EXTRA=("$@"); break ;;
    -h|--help) sed -n '2,11p' "$0"; exit 0 ;;
    *) echo "defaults_table: unknown argument '$1' (see --help)" >&2; exit 2 ;;
  esac
done
TABLE=${TABLE_CSV:-docs/results/dynamic_td3_defaults.csv}
[ -f "$TABLE" ] || echo "agent,scenario,seed,budget_updates,commit,success,collision,mean_cost,cost_limit,run,note" > "$TABLE"
for s in $SCENARIOS; do
  for seed in $SEEDS; do
    name="${TABLE_PREFIX:-D}_${s}_${seed}"
    bash deploy/experiments/train_eval.sh "$name" "$s" "$seed" "$BUDGET" "${EXTRA[@]}"
    python3 - "$name" "$TABLE" <<'PY'
import csv, sys
name, table = sys.argv[1:]
rows = [r for r in csv.DictReader(open("docs/results/runs.csv")) if r["name"] == name]
r = rows[-1]
with open(table, "a") as f:
    f.write(",".join([r["agent"].lower(), r["scenario"], r["seed"], r["budget_updates"], r["commit"], r["success"],
                      r["collision"], r["mean_cost"], r["cost_limit"], name, '"the defaults"']) + "\n")
PY
  done
done
