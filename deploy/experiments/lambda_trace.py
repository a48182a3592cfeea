#!/usr/bin/env python3
"""What the Lagrange multiplier did in training runs: for each run directory,
lambda's peak (and the update it peaked at), lambda and the windowed
training cost J_c (`lagrange_cost`) at the last status line, and the limit.
Read from each run's metrics.jsonl (the learner's status lines).

    deploy/experiments/lambda_trace.py runs/train/D15_* [...]
"""
import json
import sys


def main():
    if len(sys.argv) < 2 or sys.argv[1] in ("-h", "--help"):
        print(__doc__.strip())
        return 2
    print("| run | lambda peak (at update) | lambda at the end | J_c at the end (limit) |")
    print("|---|---|---|---|")
    for run in sys.argv[1:]:
        peak, peak_at, last = 0.0, 0, None
        try:
            for line in open(f"{run}/metrics.jsonl"):
                m = json.loads(line)
                if m.get("role") != "learner":
                    continue
                s = m["status"]
                if "lambda" not in s:
                    continue
                if s["lambda"] is not None and s["lambda"] > peak:
                    peak, peak_at = s["lambda"], s["updates"]
                last = s
        except OSError as e:
            print(f"lambda_trace: {run}: {e}", file=sys.stderr)
            continue
        if last is None:
            print(f"| {run} | no lambda in its status | | |")
            continue
        print(f"| {run.rstrip('/').split('/')[-1]} | {peak:.2f} ({peak_at}) | {last['lambda']:.2f} | "
              f"{last['lagrange_cost']:.2f} ({last['cost_limit']:g}) |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
