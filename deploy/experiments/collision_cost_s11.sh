#!/usr/bin/env bash
# Session 11 lever: the default agent with the set encoder and
# agent.collision_cost_horizon=20 (a collision counts, for the cost critic,
# as 20 steps of an absorbing unsafe state; docs/AGENTS.md, "The crash that
# looks safe"). Compare with e1_dtd3_setenc_s3d4 (same seed, horizon 0).
set -euo pipefail
cd "$(dirname "$0")/../.."
bash deploy/experiments/train_eval.sh e_setenc_collcost20_s3d4_1 s3d4 1 150000 \
  --set agent.network=SET_ENCODER --set agent.collision_cost_horizon=20
