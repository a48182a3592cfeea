#!/usr/bin/env bash
# Does compiling every static library position-independent (needed since the
# Python module links them into a shared object: CMakeLists.txt,
# CMAKE_POSITION_INDEPENDENT_CODE) cost the env or the learner speed? The
# binary of commit 85c8c6a (before PIC, the README's benchmark rows) against
# a PIC binary, alternated in rounds in the same run, on the idle machine:
#   dtd3 bench env                                        (steps/s)
#   dtd3 bench learner --kinds td3,dynamic_td3_set_encoder --obs 72
#     --batch 64 --threads 1 --updates 300 --repetitions 3 (updates/s)
# Lines go to docs/results/bench/pic_s22/<commit>_<case>.jsonl, and the
# per-case ratio PIC / before (median over rounds) is printed.
#   pic_check_s22.sh runs/bin/85c8c6a/dtd3 runs/bin/<commit>/dtd3 [ROUNDS]
set -uo pipefail
cd "$(dirname "$0")/../.."
BEFORE=${1:?binary before PIC}; AFTER=${2:?PIC binary}; ROUNDS=${3:-3}
unset OPENBLAS_CORETYPE  # OpenBLAS's own kernel choice (docs/BENCHMARKS.md)
export OPENBLAS_NUM_THREADS=1
OUT=docs/results/bench/pic_s22
mkdir -p "$OUT"
for bin in "$BEFORE" "$AFTER"; do
  c=$(basename "$(dirname "$bin")"); rm -f "$OUT/${c}_env.jsonl" "$OUT/${c}_learner.jsonl"
done
for r in $(seq "$ROUNDS"); do
  for bin in "$BEFORE" "$AFTER"; do
    c=$(basename "$(dirname "$bin")")
    "$bin" bench env >> "$OUT/${c}_env.jsonl"
    # No PyTorch reference (a missing script): only the C++ update is compared.
    "$bin" bench learner --kinds td3,dynamic_td3_set_encoder --obs 72 --batch 64 --threads 1 --updates 300 \
      --repetitions 3 --reference-script /nonexistent >> "$OUT/${c}_learner.jsonl"
  done
done
/usr/bin/python3 - "$OUT" "$(basename "$(dirname "$BEFORE")")" "$(basename "$(dirname "$AFTER")")" <<'PY'
import json, statistics, sys
out, before, after = sys.argv[1:]
def load(c, case):
    vals = {}
    for line in open(f"{out}/{c}_{case}.jsonl"):
        r = json.loads(line)
        if case == "env" and r.get("metric") == "steps_per_s":
            vals.setdefault(f"env {r['case']} {r['observation']}", []).append(r["value"])
        if case == "learner" and r.get("metric") == "updates_per_s":
            vals.setdefault(f"learner {r['agent']} batch {r['batch']}", []).append(r["value"])
    return vals
for case in ("env", "learner"):
    b, a = load(before, case), load(after, case)
    for k in b:
        mb, ma = statistics.median(b[k]), statistics.median(a.get(k, [0]))
        print(json.dumps({"case": k, before: mb, after: ma, "ratio": round(ma / mb, 3), "runs": len(b[k])}))
PY
