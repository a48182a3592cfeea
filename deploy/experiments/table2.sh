#!/usr/bin/env bash
# Table II (`dtd3 experiment --table 2`, docs/EXPERIMENTS.md): the ablation
# rows A-F (safe decision, ATREM, PAG-KF) trained and evaluated on s3d5 and
# on the noisier s3d5_noisy, 3 seeds, the defaults' budget, into
# runs/exp/table2: 36 training runs, about 9 minutes each on 2 idle cores.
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
exec "$BIN" experiment --table 2 --seeds 3 --out runs/exp/table2
