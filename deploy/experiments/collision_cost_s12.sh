#!/usr/bin/env bash
# Session 12: more seeds of the session-11 lever (the set encoder with
# agent.collision_cost_horizon=20) on s3d4, to compare with the horizon-0
# seeds e_setenc_s3d4_2 and e_setenc_s3d4_3. `collision_cost_s12.sh SEED`.
set -euo pipefail
cd "$(dirname "$0")/../.."
seed=${1:?usage: collision_cost_s12.sh SEED}
bash deploy/experiments/train_eval.sh "e_setenc_collcost20_s3d4_$seed" s3d4 "$seed" 150000 \
  --set agent.network=SET_ENCODER --set agent.collision_cost_horizon=20
