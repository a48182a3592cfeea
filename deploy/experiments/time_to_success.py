#!/usr/bin/env python3
"""Wall-clock seconds from a run's first status to the first learner status
whose windowed training success_rate reaches a threshold, from the run's
metrics.jsonl (written by `dtd3 launch`), plus the run's mean and median
learner updates/s and wall-time breakdown (the status "time_*" fields).

  time_to_success.py RUN_DIR [RUN_DIR ...] [--threshold 0.9] [--min-episodes 100] [--csv]

The success rate is the learner's window of recent training episodes of
the acting (noisy) policy, not an evaluation; an evaluation of the final
checkpoint is train_eval.sh's row."""
import argparse
import json
import sys


def summarize(run_dir, threshold, min_episodes):
    first = None
    reached = None
    rates, fractions = [], {}
    updates_at = None
    for line in open(f"{run_dir}/metrics.jsonl"):
        line = line.strip()
        if not line:
            continue
        r = json.loads(line)
        t = r["time_ns"] * 1e-9
        first = t if first is None else min(first, t)
        if r["role"] != "learner":
            continue
        s = r["status"]
        if s.get("updates_per_s", 0) > 0:
            rates.append(s["updates_per_s"])
            for k, v in s.items():
                if k.startswith("time_"):
                    fractions.setdefault(k, []).append(v)
        if reached is None and s.get("episodes", 0) >= min_episodes and s.get("success_rate", 0) >= threshold:
            reached = t
            updates_at = s.get("updates", 0)
    mean = lambda v: sum(v) / len(v) if v else 0.0
    return {
        "run": run_dir,
        "seconds_to_threshold": round(reached - first, 1) if reached is not None else None,
        "updates_at_threshold": updates_at,
        "mean_updates_per_s": round(mean(rates), 1),
        # Steady state: the median status, which the start-up ramp and the
        # last partial period do not move.
        "median_updates_per_s": round(sorted(rates)[len(rates) // 2], 1) if rates else 0.0,
        **{k: round(mean(v), 3) for k, v in sorted(fractions.items())},
    }


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("runs", nargs="+")
    p.add_argument("--threshold", type=float, default=0.9)
    p.add_argument("--min-episodes", type=int, default=100)
    p.add_argument("--csv", action="store_true", help="one CSV row per run instead of JSON lines")
    a = p.parse_args()
    rows = [summarize(r, a.threshold, a.min_episodes) for r in a.runs]
    if a.csv:
        keys = sorted({k for r in rows for k in r}, key=lambda k: (k != "run", k))
        print(",".join(keys))
        for r in rows:
            print(",".join("" if r.get(k) is None else str(r.get(k)) for k in keys))
    else:
        for r in rows:
            print(json.dumps(r))


if __name__ == "__main__":
    sys.exit(main())
