#!/usr/bin/env python3
"""README rows from a `dtd3 experiment` table<N>.csv: one row per scenario,
one column per row of the table (success mean (sd) over seeds, n = seeds),
then the paper's number for the named rows. With --by-row (Table II), one
row per table row and one column per scenario, then the paper's number.

  table_readme_rows.py TABLE.csv [--rows dynamic_td3,td3,...] [--paper-rows td3,dynamic_td3] [--cost]
  table_readme_rows.py TABLE.csv --by-row --rows A,B,C,D,E,F [--cost]"""
import argparse
import csv
import sys


def success_text(r, cost):
    text = r["success_mean"] if r["seeds"] == "1" else f"{r['success_mean']} ({r['success_sd']}, n={r['seeds']})"
    return text + (f", {r['mean_cost']}" if cost else "")


def print_by_row(by, scenarios, names, cost):
    head = ["row"] + scenarios + ["paper"]
    print("| " + " | ".join(head) + " |")
    print("|" + "---|" * len(head))
    for n in names:
        cells = [n]
        paper = "-"
        for s in scenarios:
            r = by.get((s, n))
            cells.append("-" if r is None else success_text(r, cost))
            if r is not None and r["paper_success"] and paper == "-":
                paper = r["paper_success"]
        print("| " + " | ".join(cells + [paper]) + " |")
    return 0


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("table")
    ap.add_argument("--rows", default="dynamic_td3,td3,itd3,td3_ee,sac,ddpg,apf,mpc")
    ap.add_argument("--paper-rows", default="td3,dynamic_td3")
    ap.add_argument("--cost", action="store_true", help="add the mean cost after each success")
    ap.add_argument("--by-row", action="store_true", help="one line per table row, one column per scenario")
    a = ap.parse_args()
    rows = list(csv.DictReader(open(a.table)))
    by = {(r["scenario"], r["row"]): r for r in rows}
    scenarios = list(dict.fromkeys(r["scenario"] for r in rows))
    names = [n for n in a.rows.split(",") if any(r["row"] == n for r in rows)]
    if a.by_row:
        return print_by_row(by, scenarios, names, a.cost)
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
            cells.append(success_text(r, a.cost))
        for n in paper:
            r = by.get((s, n))
            cells.append(r["paper_success"] if r is not None and r["paper_success"] else "-")
        print("| " + " | ".join(cells) + " |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
