#!/usr/bin/env bash
# The lever runs of docs/TRAINING.md rows t1.. (teacher guidance, the
# reworked Dynamic-TD3, the mixture), as they were run: each is one
# deploy/experiments/train_eval.sh call, its row appended to
# docs/results/runs.csv. Run one by name (`levers_s10.sh t1`) or all in
# order (`levers_s10.sh all`); two at a time fit the 2-core machine
# (each at about half speed: the insert credits keep the updates per env
# step, so the result does not depend on the speed).
set -euo pipefail
cd "$(dirname "$0")/../.."
run() { bash deploy/experiments/train_eval.sh "$@"; }
T="--set actor.teacher_fraction=1"
D="--set agent.kind=DYNAMIC_TD3"
case "${1:-}" in
  t1) run t1_td3_teacher_s3d4 s3d4 1 150000 $T --set agent.teacher_bc_weight=1 ;;
  d1) run d1_dtd3_teacher_s3d4 s3d4 1 150000 $D --set replay.sampler=PRIORITIZED --set agent.lagrange.cost_limit=3.5 $T --set agent.teacher_bc_weight=1 ;;
  d2) run d2_dtd3_teacher3_s3d4 s3d4 1 150000 $D $T --set agent.teacher_bc_weight=3 ;;
  t2) run t2_td3_teacher_s3d5 s3d5 1 150000 $T --set agent.teacher_bc_weight=1 ;;
  d3) run d3_dtd3_teacher3_pagkf_atrem_s3d4 s3d4 1 150000 $D $T --set agent.teacher_bc_weight=3 --set perception.pag_kf=true --set perception.atrem=true ;;
  d4) run d4_dtd3_teacher3_pagkf_s3d4 s3d4 1 150000 $D $T --set agent.teacher_bc_weight=3 --set perception.pag_kf=true ;;
  all) for r in t1 d1 d2 t2 d3 d4; do "$0" "$r"; done ;;
  *) sed -n '2,9p' "$0"; exit 2 ;;
esac
