#!/usr/bin/env python3
"""Copies the rows of one run-name prefix from docs/results/runs.csv into the
defaults table's CSV (docs/results/dynamic_td3_defaults.csv), skipping runs
already there.

    deploy/experiments/collect_defaults_rows.py --prefix T14_m5 --note "..."
"""
import argparse
import csv
import sys


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--prefix", required=True, help="run-name prefix in runs.csv (e.g. T14_m5)")
    ap.add_argument("--note", default="", help="the note column of the copied rows")
    ap.add_argument("--runs", default="docs/results/runs.csv")
    ap.add_argument("--table", default="docs/results/dynamic_td3_defaults.csv")
    args = ap.parse_args()
    have = {r["run"] for r in csv.DictReader(open(args.table))}
    new = []
    for r in csv.DictReader(open(args.runs)):
        if not r["name"].startswith(args.prefix + "_") or r["name"] in have:
            continue
        if r["success"].startswith("failed"):
            print(f"collect_defaults_rows: {r['name']} failed ({r['success']}); copied as such", file=sys.stderr)
        new.append([r["agent"].lower(), r["scenario"], r["seed"], r["budget_updates"], r["commit"], r["success"],
                    r["collision"], r["mean_cost"], r["cost_limit"], r["name"], args.note])
    with open(args.table, "a", newline="") as f:
        csv.writer(f).writerows(new)
    print(f"collect_defaults_rows: {len(new)} rows added to {args.table}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
