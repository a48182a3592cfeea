#!/usr/bin/env bash
# Session 19's benchmark rows, at one commit, into docs/results/bench/<commit>/
# (one .jsonl per benchmark, the raw lines the README rows come from):
#   transport  shm and udp, 1 / 2 / 4 writers: raw, stored (filling), wrapped, mixed
#   scale      1 ... 64 lean actors paced at 100 env steps/s (+ scale.png)
#   weights    publish-to-applied latency, 1 and 4 subscribers
#   learner    the defaults' network (dynamic_td3_set_encoder, obs 72) beside
#              td3 (MLP), batch 64 and 256, 1 and 2 threads
#   memory     one lean actor, K = 16, perception (PAG-KF + ATREM) on
#   DTD3_BIN=runs/bin/<commit>/dtd3 bench_s19.sh [transport|scale|weights|learner|memory ...]
set -uo pipefail
cd "$(dirname "$0")/../.."
BIN=${DTD3_BIN:-build/app/dtd3}
COMMIT=${DTD3_COMMIT:-$(git rev-parse --short HEAD)}
OUT=docs/results/bench/$COMMIT
mkdir -p "$OUT"
export OPENBLAS_NUM_THREADS=1
cases=("$@")
[ ${#cases[@]} -gt 0 ] || cases=(transport scale weights learner memory)
for c in "${cases[@]}"; do
  echo "== $c $(date -u +%FT%TZ) load $(cut -d' ' -f1 /proc/loadavg)" >&2
  case "$c" in
    transport) "$BIN" bench transport --seconds 2 > "$OUT/transport.jsonl" ;;
    scale) "$BIN" bench scale --seconds 20 --png "$OUT/scale.png" > "$OUT/scale.jsonl" ;;
    weights) "$BIN" bench weights --seconds 50 > "$OUT/weights.jsonl" ;;  # >= 1,000 versions per case
    learner)
      for t in 1 2; do
        "$BIN" bench learner --kinds td3,dynamic_td3_set_encoder --obs 72 --batch 64,256 --threads "$t" \
          --updates 300 --repetitions 3 > "$OUT/learner_threads$t.jsonl"
      done ;;
    memory)
      "$BIN" bench scale --actors 2 --seconds 10 --set actor.num_envs=16 --set perception.pag_kf=true \
        --set perception.atrem=true > "$OUT/memory_perception_k16.jsonl" ;;
    *) echo "bench_s19: unknown case '$c'" >&2; exit 2 ;;
  esac
  echo "   rc $? -> $OUT" >&2
done
