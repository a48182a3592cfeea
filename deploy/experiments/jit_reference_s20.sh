#!/usr/bin/env bash
# Session 20: the C++ td3 update against both PyTorch references in one
# sitting (obs 72, batch 64 and 256, 1 thread, prioritized IS weights):
# `dtd3 bench learner --kinds td3` (its own eager reference paired in the
# same command), then learner/bench/td3_update_reference.py --jit 1 (the
# TorchScript networks + foreach Adam), alternated ROUNDS times. Needs
# python3-torch (deploy/install_deps.sh --bench).
#   DTD3_BIN=runs/bin/<commit>/dtd3 jit_reference_s20.sh [ROUNDS]
set -uo pipefail
cd "$(dirname "$0")/../.."
BIN=${DTD3_BIN:-build/app/dtd3}
ROUNDS=${1:-3}
unset OPENBLAS_CORETYPE
export OPENBLAS_NUM_THREADS=1 OMP_NUM_THREADS=1
for round in $(seq 1 "$ROUNDS"); do
  for b in 64 256; do
    "$BIN" bench learner --kinds td3 --obs 72 --batch "$b" --repetitions 1 --updates 500 |
      python3 -c '
import json, sys
for l in sys.stdin:
    d = json.loads(l)
    if d["metric"] in ("updates_per_s", "reference_updates_per_s") and d.get("value"):
        print("round '"$round"' batch '"$b"' %s %.1f" % ("cpp_td3" if d["metric"] == "updates_per_s" else "eager", d["value"]))'
    /usr/bin/python3 learner/bench/td3_update_reference.py --jit 1 --obs 72 --batch "$b" --updates 500 --warmup 50 \
      --threads 1 --critic-lr 0.0003 --actor-lr 0.0001 --gamma 0.99 --n-step 3 --reward-scale 0.1 |
      python3 -c 'import json, sys; d = json.loads(sys.stdin.read()); print("round '"$round"' batch '"$b"' jit %.1f" % d["updates_per_s"])'
  done
done
