#!/usr/bin/env bash
# One command: install dependencies, build, run the main job.
#   bash deploy/run.sh             (BUILD_DIR defaults to ./build)
# Main job: evaluate the classical potential-field planner on the five paper
# scenarios, writing reports and pictures under runs/apf/.
set -euo pipefail
cd "$(dirname "$0")/.."
bash deploy/install_deps.sh
BUILD_DIR=${BUILD_DIR:-build}
export OPENBLAS_NUM_THREADS=${OPENBLAS_NUM_THREADS:-1}
cmake -S . -B "$BUILD_DIR" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo
cmake --build "$BUILD_DIR" -j "$(nproc)" --target dtd3
for s in s1d1 s3d2 s3d3 s3d4 s3d5; do
  mkdir -p "runs/apf/$s"
  "$BUILD_DIR/dtd3" eval --config "deploy/configs/$s.textproto" --policy apf --episodes 200 --seed 1 \
    --report "runs/apf/$s/report.json" --render "runs/apf/$s/pictures" --render-episodes 10
done
