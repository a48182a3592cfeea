#!/usr/bin/env bash
# Session 13: a faster multiplier. With the defaults lambda is still rising
# when the 120,000 updates end (1.6-8.1, docs/TRAINING.md "Session 13"), so
# the PID integral gain goes from 0.001 to 0.004 per episode; everything
# else is the defaults. Compare with seed 1 of the defaults table (D12_*_1).
#   DTD3_BIN=runs/bin/dtd3_8e782af DTD3_COMMIT=8e782af lambda_s13.sh SCENARIO SEED
set -euo pipefail
cd "$(dirname "$0")/../.."
s=${1:?usage: lambda_s13.sh SCENARIO SEED}
seed=${2:?usage: lambda_s13.sh SCENARIO SEED}
bash deploy/experiments/train_eval.sh "L13_ki4_${s}_${seed}" "$s" "$seed" 120000 --set agent.lagrange.ki=0.004
