#!/usr/bin/env bash
# Session 14: the 5 m teacher over the scenarios and seeds, two lanes that
# each run their runs one after another (two runs share the machine).
# Each lane first waits for the run named in WAIT_FOR (if any) to finish.
#   DTD3_BIN=runs/bin/dtd3_f99141d DTD3_COMMIT=f99141d teacher_s14_lanes.sh laneA|laneB
set -euo pipefail
cd "$(dirname "$0")/../.."
lane=${1:?usage: teacher_s14_lanes.sh laneA|laneB}
if [ -n "${WAIT_FOR:-}" ]; then
  while pgrep -f "runs/train/$WAIT_FOR/dtd3" > /dev/null; do sleep 20; done
fi
case "$lane" in
  laneA) runs=("s3d3 1" "s3d4 1" "s3d4 2" "s3d5 3") ;;
  laneB) runs=("s1d1 1" "s3d5 2" "s3d2 2" "s3d3 2") ;;
  *) echo "teacher_s14_lanes.sh: unknown lane '$lane'" >&2; exit 2 ;;
esac
for r in "${runs[@]}"; do
  # shellcheck disable=SC2086
  bash deploy/experiments/teacher_s14.sh $r 5
done
