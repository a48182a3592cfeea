#!/usr/bin/env python3
"""README rows from a `dtd3 experiment` table<N>.csv: one row per scenario,
one column per row of the table (success mean (sd) over seeds, n = seeds),
then the paper's number for the named rows.

  table_readme_rows.py TABLE.csv [--rows dynamic_td3,td3,...] [--paper-rows td3,dynamic_td3]"""
import argparse
import csv
import sys


def main():
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("table")
    ap.add_argument("--rows", default="dynamic_td3,td3,itd3,td3_ee,sac,ddpg,apf,mpc")
    ap.add_argument("--paper-rows", default="td3,dynamic_td3")
    ap.add_argument("--cost", action="store_true", help="add the mean cost after each success")
    a = ap.parse_args()
    rows = list(csv.DictReader(open(a.table)))
    by = {(r["scenario"], r["row"]): r for r in rows}
    scenarios = list(dict.fromkeys(r["scenario"] for r in rows))
    names = [n for n in a.rows.split(",") if any(r["row"] == n for r in rows)]
    paper = [n for n in a.paper_rows.split(",") if n]
    head = ["scenario"] + names + [f"paper's {n}" for n in paper]
    print("| " + " | ".join(head) + " |")
    print("|" + "---|" * len(head))
    for s in scenarios:
        cells = [s]
        for n in names:
            r = by.get((s, n))
            if r is None:
                cells.append("-")
                continue
            text = r["success_mean"] if r["seeds"] == "1" else f"{r['success_mean']} ({r['success_sd']}, n={r['seeds']})"
            if a.cost:
                text += f", {r['mean_cost']}"
            cells.append(text)
        for n in paper:
            r = by.get((s, n))
            cells.append(r["paper_success"] if r is not None and r["paper_success"] else "-")
        print("| " + " | ".join(cells) + " |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
