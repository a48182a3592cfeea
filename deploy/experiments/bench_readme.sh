#!/usr/bin/env bash
# Every benchmark row of the README "Benchmarks" table, from one binary (one
# commit), into docs/results/bench/<commit>/ (one .jsonl per benchmark: the
# raw lines the rows come from). Run it on the otherwise idle machine; the
# cases run one after the other.
#   env         dtd3 bench env, 3 runs
#   replay      dtd3 bench replay (table core and snapshot stall)
#   transport   dtd3 bench transport --seconds 2 (shm and udp, 1 / 2 / 4 writers:
#               raw, stored, wrapped, mixed with an unpaced sampler)
#   mixed20k    the mixed case on shm with the sampler paced at 20,000 items/s,
#               3 runs
#   learner     the defaults' network beside td3 (MLP), obs 72, batch 1 (the
#               update's batch-independent cost), 64 and 256, 1 and 2 threads,
#               with the eager-PyTorch reference when python3-torch is
#               installed (deploy/install_deps.sh --bench)
#   memory      one lean actor, K = 16, PAG-KF + ATREM on
#   weights     publish-to-applied latency, >= 1,000 versions per case
#   perception  dtd3 bench perception --seconds 2
#   secure      the stored case plain and in DDS Security, s3d5 (a PKI made
#               in a temporary directory with deploy/security/make_pki.sh)
#   e2e         dtd3 bench e2e on s3d5, 1 / 2 / 4 actors
#   scale       1 ... 64 lean actors paced at 100 env steps/s (+ scale.png)
# The launch row (the learner inside `dtd3 launch`) is
# deploy/experiments/learner_launch_s20.sh's. This replaces session 19's
# bench_s19.sh (the rows of commit 279f7f0, docs/results/bench/279f7f0/),
# which ran the transport, scale, weights, learner and memory cases alone.
# OpenBLAS chooses its kernels from the CPU: OPENBLAS_CORETYPE is unset
# here (the sessions' shell on this machine pins it to Haswell, which
# slows every BLAS-bound row: docs/BENCHMARKS.md, "OpenBLAS kernels").
#   DTD3_BIN=runs/bin/<commit>/dtd3 DTD3_COMMIT=<commit> bench_readme.sh [CASE ...]
set -uo pipefail
cd "$(dirname "$0")/../.."
BIN=${DTD3_BIN:-build/app/dtd3}
COMMIT=${DTD3_COMMIT:-$(git rev-parse --short HEAD)}
OUT=docs/results/bench/$COMMIT
mkdir -p "$OUT"
unset OPENBLAS_CORETYPE
export OPENBLAS_NUM_THREADS=1
cases=("$@")
[ ${#cases[@]} -gt 0 ] || cases=(env replay transport mixed20k learner memory weights perception secure e2e scale)
for c in "${cases[@]}"; do
  echo "== $c $(date -u +%FT%TZ) load $(cut -d' ' -f1 /proc/loadavg)" >&2
  case "$c" in
    env) for i in 1 2 3; do "$BIN" bench env; done > "$OUT/env.jsonl" ;;
    replay) "$BIN" bench replay > "$OUT/replay.jsonl" ;;
    transport) "$BIN" bench transport --seconds 2 > "$OUT/transport.jsonl" ;;
    mixed20k)
      for i in 1 2 3; do
        "$BIN" bench transport --transports shm --actors 1 --cases raw,stored,mixed --sample-rate 20000 --seconds 3
      done > "$OUT/mixed20k.jsonl" ;;
    learner)
      for t in 1 2; do
        "$BIN" bench learner --kinds td3,dynamic_td3_set_encoder --obs 72 --batch 1,64,256 --threads "$t" \
          --updates 300 --repetitions 3 > "$OUT/learner_threads$t.jsonl"
      done ;;
    memory)
      "$BIN" bench scale --actors 2 --seconds 10 --set actor.num_envs=16 --set perception.pag_kf=true \
        --set perception.atrem=true > "$OUT/memory_perception_k16.jsonl" ;;
    weights) "$BIN" bench weights --seconds 50 > "$OUT/weights.jsonl" ;;
    perception) "$BIN" bench perception --seconds 2 > "$OUT/perception.jsonl" ;;
    secure)
      pki=$(mktemp -d)
      bash deploy/security/make_pki.sh "$pki" > /dev/null &&
        "$BIN" bench transport --secure --config deploy/configs/s3d5.textproto --set transport.security_dir="$pki" \
          --seconds 3 > "$OUT/secure.jsonl"
      rm -rf "$pki" ;;
    e2e) "$BIN" bench e2e --config deploy/configs/s3d5.textproto --seconds 10 > "$OUT/e2e.jsonl" ;;
    scale) "$BIN" bench scale --seconds 20 --png "$OUT/scale.png" > "$OUT/scale.jsonl" ;;
    *) echo "bench_readme: unknown case '$c'" >&2; exit 2 ;;
  esac
  echo "   rc $? -> $OUT" >&2
done
