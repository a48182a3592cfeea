#!/usr/bin/env bash
# Session 13: the rest of the defaults table (seed 3 on the five paper
# scenarios, seed 2 on s1d1), on the binary of the session-12 rows, in two
# lanes so two runs share the 2-core machine:
#   TABLE_PREFIX=D12 DTD3_BIN=runs/bin/dtd3_8e782af DTD3_COMMIT=8e782af \
#     deploy/experiments/defaults_s13.sh laneA|laneB
set -euo pipefail
cd "$(dirname "$0")/../.."
case "${1:-}" in
  laneA) bash deploy/experiments/defaults_table.sh --budget 120000 --seeds 3 --scenarios "s3d5 s3d3"
         bash deploy/experiments/defaults_table.sh --budget 120000 --seeds 2 --scenarios "s1d1" ;;
  laneB) bash deploy/experiments/defaults_table.sh --budget 120000 --seeds 3 --scenarios "s3d4 s3d2 s1d1" ;;
  *) sed -n '2,6p' "$0"; exit 2 ;;
esac
