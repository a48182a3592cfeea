#!/usr/bin/env bash
# Session 14: how safe can the teacher fly? The MPC planner (the actors'
# teacher) evaluated with stronger clearance settings on held-out episodes
# (--seed 2, 200 episodes), one CSV row per (variant, scenario) in
# ${RESULTS_CSV:-docs/results/mpc_clearance.csv}:
#   variant,scenario,eval_seed,episodes,success,collision,mean_cost,sets,commit
# The student pays more than its teacher (docs/TRAINING.md "Session 13"), so
# a teacher that pays less is the first lever on the cost limits.
#   DTD3_BIN=runs/bin/dtd3_<commit> DTD3_COMMIT=<commit> mpc_clearance_s14.sh [SCENARIO ...]
# VARIANTS="name|--set a=b;name2|--set c=d" replaces the list below.
set -euo pipefail
cd "$(dirname "$0")/../.."
BIN=${DTD3_BIN:-build/app/dtd3}
COMMIT=${DTD3_COMMIT:-$(git rev-parse --short HEAD)}
CSV=${RESULTS_CSV:-docs/results/mpc_clearance.csv}
scenarios=("$@")
[ ${#scenarios[@]} -gt 0 ] || scenarios=(s3d2 s3d3 s3d4 s3d5)
variants=(
  "default|"
  "cw30|--set mpc.clearance_weight=30"
  "cw100|--set mpc.clearance_weight=100"
  "m4|--set mpc.clearance_margin_m=4"
  "m4cw30|--set mpc.clearance_margin_m=4 --set mpc.clearance_weight=30"
  "pad1|--set mpc.threat_pad_m=1.0"
)
if [ -n "${VARIANTS:-}" ]; then IFS=';' read -r -a variants <<< "$VARIANTS"; fi
[ -f "$CSV" ] || echo "variant,scenario,eval_seed,episodes,success,collision,mean_cost,sets,commit" > "$CSV"
out=runs/mpc_clearance; mkdir -p "$out"
export OPENBLAS_NUM_THREADS=1
for s in "${scenarios[@]}"; do
  for v in "${variants[@]}"; do
    name=${v%%|*}; sets=${v#*|}
    # shellcheck disable=SC2086
    "$BIN" eval --policy mpc --config "deploy/configs/$s.textproto" --episodes 200 --seed 2 $sets \
      --report "$out/${name}_$s.json" > "$out/${name}_$s.out" 2>&1
    python3 - "$out/${name}_$s.json" "$name" "$s" "$sets" "$COMMIT" >> "$CSV" <<'PY'
import json, sys
path, name, s, sets, commit = sys.argv[1:]
r = json.load(open(path))
print(f'{name},{s},2,200,{r["success_rate"]:.3f},{r["collision_rate"]:.3f},{r["mean_cost"]:.3f},"{sets.replace("--set ", "")}",{commit}')
PY
    tail -1 "$CSV"
  done
done
