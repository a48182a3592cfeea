#!/usr/bin/env python3
"""Prints the per-run Markdown rows of docs/results/dynamic_td3_defaults.md
for the runs of the given run-name prefixes (from docs/results/runs.csv),
in scenario then seed order, with the same seed's result of a reference
prefix beside each (the 3 m teacher's D12 runs by default).

    deploy/experiments/defaults_md_rows.py --prefix T14_m5 --prefix D15 [--reference D12]
"""
import argparse
import csv
import sys

ORDER = ["s1d1", "s3d2", "s3d3", "s3d4", "s3d5"]


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--prefix", action="append", required=True, help="run-name prefix; repeat for several")
    ap.add_argument("--reference", default="D12", help="prefix of the same-seed column (default D12)")
    ap.add_argument("--runs", default="docs/results/runs.csv")
    args = ap.parse_args()
    rows = list(csv.DictReader(open(args.runs)))
    ref = {(r["scenario"], r["seed"]): r for r in rows if r["name"].startswith(args.reference + "_")}
    sel = [r for r in rows if any(r["name"].startswith(p + "_") for p in args.prefix)]
    if not sel:
        print(f"defaults_md_rows: no runs with prefix {args.prefix} in {args.runs}", file=sys.stderr)
        return 2
    sel.sort(key=lambda r: (ORDER.index(r["scenario"]) if r["scenario"] in ORDER else 99, int(r["seed"])))
    for r in sel:
        sets = r["sets"].strip()
        how = f"{r['commit']} + {sets}" if sets else f"{r['commit']}, the defaults"
        if r["success"].startswith("failed"):
            print(f"| {r['scenario']} | {r['seed']} / {r['seed']}000 | {int(r['budget_updates']):,} updates | "
                  f"{r['name']} ({how}) | {r['success']} | | | | {r['wall_s']} s | |")
            continue
        ref_r = ref.get((r["scenario"], r["seed"]))
        ref_cell = f"{ref_r['success']} / {ref_r['mean_cost']}" if ref_r else "-"
        print(f"| {r['scenario']} | {r['seed']} / {r['seed']}000 | {int(r['budget_updates']):,} updates | "
              f"{r['name']} ({how}) | {r['success']} | {r['collision']} | {r['out_of_bounds']} | "
              f"{r['mean_cost']} ({r['cost_limit']}) | {r['wall_s']} s | {ref_cell} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
