#!/usr/bin/env bash
# Session 14: a teacher that keeps out of the safety margin. The MPC planner
# with mpc.clearance_margin_m=4 (its clearance cost starts 4 m from a padded
# obstacle instead of 3 m, the env's cost margin) pays 1.52 / 1.62 per
# episode on s3d4 / s3d5 against 3.57 / 3.76 at equal or better success
# (docs/results/mpc_clearance.csv). The actors' teacher uses the same `mpc`
# settings, so the student learns from the safer planner; everything else
# is the defaults. Compare with the defaults table (D12_*).
#   DTD3_BIN=runs/bin/dtd3_<commit> DTD3_COMMIT=<commit> teacher_s14.sh SCENARIO SEED [MARGIN]
set -euo pipefail
cd "$(dirname "$0")/../.."
s=${1:?usage: teacher_s14.sh SCENARIO SEED [MARGIN]}
seed=${2:?usage: teacher_s14.sh SCENARIO SEED [MARGIN]}
m=${3:-4}
bash deploy/experiments/train_eval.sh "T14_m${m}_${s}_${seed}" "$s" "$seed" 120000 --set mpc.clearance_margin_m="$m"
