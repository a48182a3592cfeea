#!/usr/bin/env bash
# One training run and its evaluation, recorded as a CSV row: what every
# result row in docs/results/ comes from.
#
#   deploy/experiments/train_eval.sh NAME SCENARIO SEED BUDGET_UPDATES [--set path=value ...]
#
# - trains `dtd3 launch --actors 2 --config deploy/configs/SCENARIO.textproto`
#   into runs/train/NAME with --set agent.seed=SEED --set actor.seed=SEED000,
#   --set run.budget_updates=BUDGET_UPDATES and the given --set lines, on a
#   DDS domain and namespace of its own (derived from NAME), so runs can go
#   on beside tests and other runs;
# - evaluates runs/train/NAME/checkpoint with the run's own resolved config
#   on 200 episodes, --seed 1 (the planners' episodes), into eval.json;
# - appends one row to ${RESULTS_CSV:-docs/results/runs.csv}:
#   name,scenario,seed,budget_updates,commit,agent,success,collision,
#   out_of_bounds,timeout,mean_cost,cost_limit,wall_s,sets
#   (a failed run still gets its row, with status in the success column).
# LAUNCH_ARGS (environment) adds `dtd3 launch` flags; they are not in the
# row's sets column, so a script that uses them records them itself.
# The binary is copied into the run directory first (DTD3_BIN, default
# build/app/dtd3, and the dtd3-actor beside it), so rebuilding while runs
# are queued changes no queued run.
set -uo pipefail
cd "$(dirname "$0")/../.."
if [ $# -lt 4 ] || [ "$1" = "-h" ] || [ "$1" = "--help" ]; then
  sed -n '2,21p' "$0"; exit 2
fi
NAME=$1; SCENARIO=$2; SEED=$3; BUDGET=$4; shift 4
SETS=("$@")
CONFIG=deploy/configs/$SCENARIO.textproto
[ -f "$CONFIG" ] || { echo "train_eval: no scenario config $CONFIG" >&2; exit 2; }
RUN=runs/train/$NAME
CSV=${RESULTS_CSV:-docs/results/runs.csv}
rm -rf "$RUN"; mkdir -p "$RUN"
cp "${DTD3_BIN:-build/app/dtd3}" "$RUN/dtd3" || exit 2
# The lean actor beside it, if there is one (dtd3 launch then runs it).
LEAN="$(dirname "${DTD3_BIN:-build/app/dtd3}")/dtd3-actor"
[ -x "$LEAN" ] && cp "$LEAN" "$RUN/dtd3-actor"
COMMIT=${DTD3_COMMIT:-$(git rev-parse --short HEAD)}
# A domain in [100, 199] and a namespace from the name.
DOMAIN=$((100 + $(printf '%s' "$NAME" | cksum | cut -d' ' -f1) % 100))
NS="tr_$(printf '%s' "$NAME" | tr -c 'a-zA-Z0-9_' '_')"
export OPENBLAS_NUM_THREADS=1
start=$(date +%s)
# LAUNCH_ARGS: more `dtd3 launch` flags (e.g. --pin-learner), space-separated.
# shellcheck disable=SC2086
"$RUN/dtd3" launch --actors 2 ${LAUNCH_ARGS:-} --config "$CONFIG" --run-dir "$RUN" \
  --set run.budget_updates="$BUDGET" --set agent.seed="$SEED" --set actor.seed="${SEED}000" \
  --set transport.domain_id="$DOMAIN" --set transport.run_namespace="$NS" "${SETS[@]}" > "$RUN/launch.out" 2>&1
rc=$?
wall=$(( $(date +%s) - start ))
if [ $rc -eq 0 ]; then
  "$RUN/dtd3" eval --config "$RUN/config.textproto" --checkpoint "$RUN/checkpoint" --episodes 200 --seed 1 \
    --report "$RUN/eval.json" > "$RUN/eval.out" 2>&1 || rc=$?
fi
[ -f "$CSV" ] || echo "name,scenario,seed,budget_updates,commit,agent,success,collision,out_of_bounds,timeout,mean_cost,cost_limit,wall_s,sets" > "$CSV"
python3 - "$RUN" "$NAME" "$SCENARIO" "$SEED" "$BUDGET" "$COMMIT" "$rc" "$wall" "${SETS[*]:-}" >> "$CSV" <<'PY'
import json, re, sys
run, name, scenario, seed, budget, commit, rc, wall, sets = sys.argv[1:]
cfg = open(f"{run}/config.textproto").read() if rc == "0" else ""
kind = re.search(r"kind:\s*(\w+)", cfg) or re.search(r"optional Kind kind = 1 \[default = (\w+)\]", open("idl/config.proto").read())
limit = re.search(r"cost_limit:\s*([0-9.eE+-]+)", cfg)
row = [name, scenario, seed, budget, commit, kind.group(1) if kind else "", ]
if rc == "0":
    r = json.load(open(f"{run}/eval.json"))
    row += [f"{r.get(k, 0):.3f}" for k in ("success_rate", "collision_rate", "out_of_bounds_rate", "timeout_rate")]
    row += [f"{r.get('mean_cost', 0):.2f}", limit.group(1) if limit else ""]
else:
    row += [f"failed rc {rc}", "", "", "", "", ""]
# A run stopped before its budget (a signal, a failure) says so in its row.
note = sets.replace('--set ', '')
try:
    done = int(re.search(r"^updates (\d+)", open(f"{run}/checkpoint/manifest.txt").read(), re.M).group(1))
    if done < int(budget):
        note = f"STOPPED at {done} of {budget} updates; " + note
except (OSError, AttributeError):
    pass
row += [wall, '"' + note + '"']
print(",".join(map(str, row)))
PY
tail -1 "$CSV"
