#!/usr/bin/env bash
# A chaos soak of a real cluster: deploy/soak.sh --minutes M [--seed S]
# [--actors 4] [--dtd3 build/app/dtd3] [--link-cut] (docs/SOAK.md; the script is
# deploy/soak.py). Exits 0 only if every check of its table holds.
set -euo pipefail
cd "$(dirname "$0")/.."
export OPENBLAS_NUM_THREADS=${OPENBLAS_NUM_THREADS:-1}
exec python3 deploy/soak.py "$@"
