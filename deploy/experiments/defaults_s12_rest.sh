#!/usr/bin/env bash
# Session 12, the rest of defaults_s12.sh on a frozen binary (DTD3_BIN, so
# that builds in build/ cannot touch queued runs): waits for the given
# PID (a running train_eval.sh) to end, records its short row, then runs
# the given scenarios at seed 1, 120,000 updates.
#   DTD3_BIN=... DTD3_COMMIT=... defaults_s12_rest.sh WAIT_PID DONE_NAME "SCENARIOS"
set -euo pipefail
cd "$(dirname "$0")/../.."
pid=$1; done_name=$2; scenarios=$3
while kill -0 "$pid" 2>/dev/null; do sleep 10; done
if [ -n "$done_name" ]; then
  python3 - "$done_name" docs/results/dynamic_td3_defaults.csv <<'PY'
import csv, sys
name, table = sys.argv[1:]
r = [r for r in csv.DictReader(open("docs/results/runs.csv")) if r["name"] == name][-1]
with open(table, "a") as f:
    f.write(",".join([r["agent"].lower(), r["scenario"], r["seed"], r["budget_updates"], r["commit"], r["success"],
                      r["collision"], r["mean_cost"], r["cost_limit"], name, '"the defaults"']) + "\n")
PY
fi
[ -n "$scenarios" ] && TABLE_PREFIX=D12 bash deploy/experiments/defaults_table.sh --budget 120000 --seeds 1 --scenarios "$scenarios"
