#!/usr/bin/env bash
# One command: install dependencies, build, run the main job.
#   bash deploy/run.sh             (BUILD_DIR defaults to ./build)
# Main job:
#   1. train TD3 as a distributed service (1 replay + 1 learner + 2 actor
#      processes over Fast DDS) on the easy arena, into runs/td3_easy;
#   2. evaluate the trained policy with the fixed-seed evaluator;
#   3. evaluate the classical planners on the five paper scenarios: the
#      potential field and the sampling MPC (reports and pictures under
#      runs/apf/<scenario> and runs/mpc/<scenario>).
set -euo pipefail
cd "$(dirname "$0")/.."
bash deploy/install_deps.sh
BUILD_DIR=${BUILD_DIR:-build}
export OPENBLAS_NUM_THREADS=${OPENBLAS_NUM_THREADS:-1}
cmake -S . -B "$BUILD_DIR" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo
cmake --build "$BUILD_DIR" -j "$(nproc)" --target dtd3
DTD3="$BUILD_DIR/dtd3"
[ -x "$DTD3" ] || DTD3="$BUILD_DIR/app/dtd3"

rm -rf runs/td3_easy
"$DTD3" launch --config deploy/configs/easy.textproto --actors 2 --run-dir runs/td3_easy
"$DTD3" eval --config deploy/configs/easy.textproto --checkpoint runs/td3_easy/checkpoint \
  --episodes 200 --seed 1 --report runs/td3_easy/eval.json --render runs/td3_easy/pictures --render-episodes 10

for p in apf mpc; do
  for s in s1d1 s3d2 s3d3 s3d4 s3d5; do
    mkdir -p "runs/$p/$s"
    "$DTD3" eval --config "deploy/configs/$s.textproto" --policy $p --episodes 200 --seed 1 \
      --report "runs/$p/$s/report.json" --render "runs/$p/$s/pictures" --render-episodes 10
  done
done
