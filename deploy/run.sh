#!/usr/bin/env bash
# One command: install dependencies, build, run the main job.
#   bash deploy/run.sh             (BUILD_DIR defaults to ./build)
# Main job:
#   1. train the default agent (idl/config.proto: Dynamic-TD3 with the set
#      encoder and the MPC teacher) as a distributed service (1 replay + 1
#      learner + 2 actor processes over Fast DDS) on the paper's s1d1
#      scenario for the default budget, 120,000 updates (about 13 minutes
#      on 2 cores), into runs/main_s1d1 (with its training curves in
#      plots/);
#   2. evaluate the trained policy on all five paper scenarios with the
#      fixed-seed evaluator (200 episodes, --seed 1), beside the classical
#      planners: the potential field and the sampling MPC (reports under
#      runs/main_s1d1/eval/<scenario>.json and runs/{apf,mpc}/<scenario>,
#      pictures of the first 10 episodes of each);
#   3. print one table: success, collision and mean cost per scenario for
#      the policy, the APF and the MPC.
set -euo pipefail
cd "$(dirname "$0")/.."
bash deploy/install_deps.sh
BUILD_DIR=${BUILD_DIR:-build}
export OPENBLAS_NUM_THREADS=${OPENBLAS_NUM_THREADS:-1}
cmake -S . -B "$BUILD_DIR" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo
cmake --build "$BUILD_DIR" -j "$(nproc)" --target dtd3
DTD3="$BUILD_DIR/dtd3"
[ -x "$DTD3" ] || DTD3="$BUILD_DIR/app/dtd3"

RUN=runs/main_s1d1
rm -rf "$RUN"
"$DTD3" launch --config deploy/configs/s1d1.textproto --actors 2 --run-dir "$RUN"
mkdir -p "$RUN/eval"
for s in s1d1 s3d2 s3d3 s3d4 s3d5; do
  # The run's own config carries its perception settings; the scenario's
  # obstacle counts and cost limit come from the scenario's file.
  "$DTD3" eval --config "deploy/configs/$s.textproto" --checkpoint "$RUN/checkpoint" --episodes 200 --seed 1 \
    --report "$RUN/eval/$s.json" --render "$RUN/eval/pictures_$s" --render-episodes 10
  for p in apf mpc; do
    mkdir -p "runs/$p/$s"
    "$DTD3" eval --config "deploy/configs/$s.textproto" --policy $p --episodes 200 --seed 1 \
      --report "runs/$p/$s/report.json" --render "runs/$p/$s/pictures" --render-episodes 10
  done
done
python3 - "$RUN" <<'PY'
import json, sys
run = sys.argv[1]
print("| scenario | trained on s1d1: success (collision, cost) | APF | MPC |")
print("|---|---|---|---|")
for s in ["s1d1", "s3d2", "s3d3", "s3d4", "s3d5"]:
    cells = []
    for path in (f"{run}/eval/{s}.json", f"runs/apf/{s}/report.json", f"runs/mpc/{s}/report.json"):
        r = json.load(open(path))
        cells.append(f"{r.get('success_rate', 0):.3f} ({r.get('collision_rate', 0):.3f}, {r.get('mean_cost', 0):.2f})")
    print(f"| {s} | " + " | ".join(cells) + " |")
PY
