#!/usr/bin/env bash
# Table II (`dtd3 experiment --table 2`, docs/EXPERIMENTS.md): the ablation
# rows A-F (safe decision, ATREM, PAG-KF) trained on s3d5 as in the paper,
# 3 seeds, the defaults' budget, each evaluated on s3d5 and on the noisier
# s3d5_noisy, into runs/exp/table2: 18 training runs, about 8 minutes each
# on 2 idle cores. (Session 21 began it per scenario, training on
# s3d5_noisy too; its s3d5 cells are the same cells, and are evaluated on
# s3d5_noisy when this command reaches them.)
# Resumable: run the same command again (finished cells are skipped, an
# interrupted one resumes from its checkpoint). The binary is frozen in
# runs/bin/<commit>/ so every cell trains with the same one; pass the same
# DTD3_BIN to resume.
#   DTD3_BIN=runs/bin/<commit>/dtd3 table2.sh
set -uo pipefail
cd "$(dirname "$0")/../.."
BIN=${DTD3_BIN:?set DTD3_BIN=runs/bin/<commit>/dtd3 (copy build/app/dtd3 and dtd3-actor there first)}
unset OPENBLAS_CORETYPE  # OpenBLAS's own kernel choice (docs/BENCHMARKS.md, "OpenBLAS kernels")
export OPENBLAS_NUM_THREADS=1
exec "$BIN" experiment --table 2 --seeds 3 --train-on s3d5 --out runs/exp/table2
