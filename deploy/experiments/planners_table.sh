#!/usr/bin/env bash
# The README's classical-planner table: the APF, the MPC on the default
# observation and on the paper's 29 values, and the MPC oracle, on the
# 200 evaluation episodes of --seed 1 of each scenario. One CSV row per
# (policy, scenario) in ${RESULTS_CSV:-docs/results/planners.csv}:
#   policy,scenario,eval_seed,episodes,success,collision,mean_cost,decision_ms,sets,commit
#   DTD3_BIN=runs/bin/dtd3_<commit> DTD3_COMMIT=<commit> planners_table.sh [--set path=value ...]
set -euo pipefail
cd "$(dirname "$0")/../.."
BIN=${DTD3_BIN:-build/app/dtd3}
COMMIT=${DTD3_COMMIT:-$(git rev-parse --short HEAD)}
CSV=${RESULTS_CSV:-docs/results/planners.csv}
SETS=("$@")
out=runs/planners; mkdir -p "$out"
[ -f "$CSV" ] || echo "policy,scenario,eval_seed,episodes,success,collision,mean_cost,decision_ms,sets,commit" > "$CSV"
export OPENBLAS_NUM_THREADS=1
rows=("apf|--policy apf" "mpc|--policy mpc" "mpc_paper_obs|--policy mpc --set env.observation=PAPER"
      "mpc_oracle|--policy mpc-oracle")
for s in s1d1 s3d2 s3d3 s3d4 s3d5; do
  for r in "${rows[@]}"; do
    name=${r%%|*}; args=${r#*|}
    # shellcheck disable=SC2086
    "$BIN" eval --config "deploy/configs/$s.textproto" $args "${SETS[@]}" --episodes 200 --seed 1 \
      --report "$out/${name}_$s.json" > "$out/${name}_$s.out" 2>&1
    python3 - "$out/${name}_$s.json" "$name" "$s" "${SETS[*]:-}" "$COMMIT" >> "$CSV" <<'PY'
import json, sys
path, name, s, sets, commit = sys.argv[1:]
r = json.load(open(path))
print(f'{name},{s},1,200,{r["success_rate"]:.3f},{r["collision_rate"]:.3f},{r["mean_cost"]:.3f},'
      f'{r.get("decision_ms", 0):.3f},"{sets.replace("--set ", "")}",{commit}')
PY
    tail -1 "$CSV"
  done
done
