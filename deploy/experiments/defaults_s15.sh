#!/usr/bin/env bash
# Session 15: the seeds still missing for three per scenario of Dynamic-TD3
# with the defaults (since c3efd82 the teacher MPC keeps 5 m, so no --set is
# needed; seeds 1-2 ran in session 14 as T14_m5_* with the same settings
# given by --set). Two lanes that each run their runs one after another
# (two runs share the machine); 120k updates, as the T14_m5 runs.
#   DTD3_BIN=runs/bin/dtd3_<commit> DTD3_COMMIT=<commit> defaults_s15.sh laneA|laneB
set -euo pipefail
cd "$(dirname "$0")/../.."
lane=${1:?usage: defaults_s15.sh laneA|laneB}
case "$lane" in
  laneA) runs=("s3d3 3" "s3d4 3" "s1d1 3") ;;
  laneB) runs=("s1d1 2" "s3d2 3") ;;
  *) echo "defaults_s15.sh: unknown lane '$lane'" >&2; exit 2 ;;
esac
for r in "${runs[@]}"; do
  set -- $r
  bash deploy/experiments/train_eval.sh "D15_$1_$2" "$1" "$2" 120000
done
