#!/usr/bin/env bash
# Session 12: the defaults table (the set encoder, collision cost horizon 20,
# 120,000 updates: the defaults of this commit), seed 1 on the five paper
# scenarios, in two lanes so two runs share the 2-core machine.
#   defaults_s12.sh lane1|lane2|seed2 SCENARIO
set -euo pipefail
cd "$(dirname "$0")/../.."
case "${1:-}" in
  lane1) bash deploy/experiments/defaults_table.sh --budget 120000 --seeds 1 --scenarios "s3d4 s3d5 s1d1" ;;
  lane2) bash deploy/experiments/defaults_table.sh --budget 120000 --seeds 1 --scenarios "s3d2 s3d3" ;;
  # Seed 2 of the two hardest scenarios, on the binary of seed 1's runs:
  # TABLE_PREFIX=D12 DTD3_BIN=runs/bin/dtd3_8e782af DTD3_COMMIT=8e782af defaults_s12.sh seed2 SCENARIO
  seed2) bash deploy/experiments/defaults_table.sh --budget 120000 --seeds 2 --scenarios "${2:?scenario}" ;;
  *) sed -n '2,5p' "$0"; exit 2 ;;
esac
