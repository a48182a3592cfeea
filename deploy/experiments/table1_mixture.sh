#!/usr/bin/env bash
# Table I with one policy per agent and seed trained on the mixture of the
# five scenarios (`dtd3 experiment --train-on mixture`, docs/EXPERIMENTS.md),
# 3 seeds, the defaults' budget, both planners, into runs/exp/table1_mixture.
# Resumable: run the same command again (it skips finished cells and
# resumes an interrupted one from its checkpoint). The binary is frozen in
# runs/bin/<commit>/ so that every cell of the table trains with the same
# one, whoever rebuilds build/ in between; pass the same DTD3_BIN to resume.
# AGENTS picks the rows (default: Dynamic-TD3 and TD3 first, the headline
# pair; then `AGENTS=all` adds the other four to the same table).
#   DTD3_BIN=runs/bin/<commit>/dtd3 table1_mixture.sh
set -uo pipefail
cd "$(dirname "$0")/../.."
BIN=${DTD3_BIN:?set DTD3_BIN=runs/bin/<commit>/dtd3 (copy build/app/dtd3 and dtd3-actor there first)}
AGENTS=${AGENTS:-dynamic_td3,td3}
agents=(--agents "$AGENTS")
[ "$AGENTS" = all ] && agents=()
unset OPENBLAS_CORETYPE  # OpenBLAS's own kernel choice (docs/BENCHMARKS.md, "OpenBLAS kernels")
export OPENBLAS_NUM_THREADS=1
exec "$BIN" experiment --table 1 --seeds 3 --train-on mixture "${agents[@]}" --out runs/exp/table1_mixture
