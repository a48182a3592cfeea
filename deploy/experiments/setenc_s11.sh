#!/usr/bin/env bash
# The set-encoder seeds of docs/results/dynamic_td3_defaults.md (session 11):
# the default agent (Dynamic-TD3 + teacher) with agent.network=SET_ENCODER on
# the two hardest scenarios, 150k updates each, one
# deploy/experiments/train_eval.sh call per run (its row in
# docs/results/runs.csv). `setenc_s11.sh lane1` and `setenc_s11.sh lane2`
# run the two halves of the list one after another; started together they
# keep the 2-core machine busy with two runs at a time. `setenc_s11.sh NAME`
# runs one.
set -euo pipefail
cd "$(dirname "$0")/../.."
SE="--set agent.network=SET_ENCODER"
run() { bash deploy/experiments/train_eval.sh "$@"; }
case "${1:-}" in
  e_s3d4_2) run e_setenc_s3d4_2 s3d4 2 150000 $SE ;;
  e_s3d4_3) run e_setenc_s3d4_3 s3d4 3 150000 $SE ;;
  e_s3d5_1) run e_setenc_s3d5_1 s3d5 1 150000 $SE ;;
  e_s3d5_2) run e_setenc_s3d5_2 s3d5 2 150000 $SE ;;
  e_s3d5_3) run e_setenc_s3d5_3 s3d5 3 150000 $SE ;;
  lane1) for r in e_s3d4_2 e_s3d4_3 e_s3d5_3; do "$0" "$r"; done ;;
  lane2) for r in e_s3d5_1 e_s3d5_2; do "$0" "$r"; done ;;
  *) sed -n '2,9p' "$0"; exit 2 ;;
esac
