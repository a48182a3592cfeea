#!/usr/bin/env python3
"""One row per finished training cell of a `dtd3 experiment` output directory:
the runs.csv kept beside each table in docs/results/.

  experiment_runs_csv.py OUT_DIR --command "..." [--default-commit C] [--planner-commit C]
                         [--skip CELL_PREFIX ...] > runs.csv

Columns: cell, row, seed, budget_updates (the checkpoint's updates), wall_s
(the run's first to last learner status: a resumed cell's includes the time it
was stopped), commit (the checkpoint manifest's `commit`; binaries before the
build commit was recorded wrote none, so --default-commit names theirs) and the
command. Planner cells are listed with empty budget and wall time and the
commit of --planner-commit (the binary that evaluated them). --skip leaves out
the cells under a prefix (cells of an earlier plan kept in the same OUT_DIR)."""
import argparse
import csv
import json
import os
import sys


def manifest(path):
    out = {}
    if os.path.exists(path):
        for line in open(path):
            k, _, v = line.strip().partition(" ")
            out[k] = v
    return out


def wall_s(metrics):
    times = []
    if os.path.exists(metrics):
        for line in open(metrics):
            if '"role":"learner"' in line:
                times.append(json.loads(line)["time_ns"])
    return round((times[-1] - times[0]) * 1e-9) if len(times) > 1 else ""


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("out_dir")
    ap.add_argument("--command", required=True)
    ap.add_argument("--default-commit", default="")
    ap.add_argument("--planner-commit", default="")
    ap.add_argument("--skip", action="append", default=[])
    a = ap.parse_args()
    cells = os.path.join(a.out_dir, "cells")
    if not os.path.isdir(cells):
        print(f"experiment_runs_csv: no {cells}", file=sys.stderr)
        return 2
    w = csv.writer(sys.stdout)
    w.writerow(["cell", "row", "seed", "budget_updates", "wall_s", "commit", "command"])
    for root, dirs, files in sorted(os.walk(cells)):
        dirs.sort()
        if "done" not in files:
            continue
        cell = os.path.relpath(root, cells)
        if any(cell.startswith(p) for p in a.skip):
            continue
        parts = cell.split("/")
        run = os.path.join(root, "run")
        if not os.path.isdir(run):  # a planner
            w.writerow([cell, parts[0], 0, "", "", a.planner_commit, a.command])
            continue
        m = manifest(os.path.join(run, "checkpoint", "manifest.txt"))
        w.writerow([cell, parts[0], parts[-1].removeprefix("seed"), m.get("updates", ""),
                    wall_s(os.path.join(run, "metrics.jsonl")), m.get("commit", a.default_commit), a.command])
    return 0


if __name__ == "__main__":
    sys.exit(main())
