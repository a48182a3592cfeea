#!/usr/bin/env bash
# Session 20: the mixed transport case (one shm writer into the replay
# server while a client samples) against the client's pace, to see how the
# stored rate depends on the sampled rate. `dtd3 bench transport --cases
# mixed --sample-rate R` for R in RATES (0 = unpaced), ROUNDS alternated
# rounds; one line per run: asked, served items/s, stored M/s, the server's
# and the writer's cores.
#   DTD3_BIN=runs/bin/<commit>/dtd3 mixed_sweep_s20.sh [ROUNDS] [RATES]
set -uo pipefail
cd "$(dirname "$0")/../.."
BIN=${DTD3_BIN:-build/app/dtd3}
ROUNDS=${1:-2}
RATES=${2:-"0 10000 20000 30000 40000"}
for round in $(seq 1 "$ROUNDS"); do
  for r in $RATES; do
    "$BIN" bench transport --transports shm --actors 1 --cases mixed --seconds 3 --sample-rate "$r" 2>/dev/null |
      python3 -c '
import json, sys
for l in sys.stdin:
    d = json.loads(l)
    print("round '"$round"' asked %s served %.0f items/s stored %.3f M/s replay %.2f cores writer %.2f cores" % (
        "'"$r"'", d.get("sampled_items_per_s", 0), d["value"] / 1e6, d.get("replay_cores", 0), d.get("writers_cores", 0)))'
  done
done
