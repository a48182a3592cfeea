#!/usr/bin/env bash
# Session 11 lever: the default agent with the set encoder and the teacher's
# term annealed to zero at 100k of the 150k updates, so the last third is
# constrained RL alone (does lambda then lower the cost?). Compare with
# e1_dtd3_setenc_s3d4 (same seed, teacher kept at weight 3 throughout).
set -euo pipefail
cd "$(dirname "$0")/../.."
bash deploy/experiments/train_eval.sh e_setenc_bcdecay100k_s3d4_1 s3d4 1 150000 \
  --set agent.network=SET_ENCODER --set agent.teacher_bc_decay_updates=100000
