#!/usr/bin/env python3
"""Mean and spread over seeds of the defaults table's rows.

    deploy/experiments/summarize_defaults.py [--prefix D12 [--prefix D15 ...]] [--csv docs/results/dynamic_td3_defaults.csv]

Prints one Markdown row per scenario: seeds, success mean and sample
standard deviation, min-max, mean cost and its spread, the cost limit.
Every run of the prefixes counts; none is dropped.
"""
import argparse
import csv
import statistics
import sys

ORDER = ["s1d1", "s3d2", "s3d3", "s3d4", "s3d5"]


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--prefix", action="append",
                    help="run-name prefix of the table's rows; repeat to pool runs of several (default D12)")
    ap.add_argument("--csv", default="docs/results/dynamic_td3_defaults.csv")
    args = ap.parse_args()
    prefixes = args.prefix or ["D12"]
    rows = [r for r in csv.DictReader(open(args.csv)) if any(r["run"].startswith(p + "_") for p in prefixes)]
    if not rows:
        print(f"summarize_defaults: no rows with run prefix {prefixes} in {args.csv}", file=sys.stderr)
        return 2
    print("| scenario | seeds | success mean (sd) | min-max | mean cost (sd) | limit |")
    print("|---|---|---|---|---|---|")
    for s in ORDER + sorted({r["scenario"] for r in rows} - set(ORDER)):
        sel = [r for r in rows if r["scenario"] == s]
        if not sel:
            continue
        succ = [float(r["success"]) for r in sel]
        cost = [float(r["mean_cost"]) for r in sel]
        sd = lambda v: statistics.stdev(v) if len(v) > 1 else float("nan")
        seeds = " ".join(sorted(r["seed"] for r in sel))
        print(f"| {s} | {seeds} | {statistics.mean(succ):.3f} ({sd(succ):.3f}) | {min(succ):.3f}-{max(succ):.3f} "
              f"| {statistics.mean(cost):.2f} ({sd(cost):.2f}) | {sel[0]['cost_limit']} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
