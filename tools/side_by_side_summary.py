#!/usr/bin/env python3
"""The side-by-side table and plot from deploy/experiments/side_by_side.sh's runs.

  side_by_side_summary.py RUNS_DIR [--threshold 0.9] [--out docs/results/side_by_side]

For every run directory <arm>_<scenario>_s<seed>: the training success rate
(the last 100 training episodes) against wall-clock seconds, from dtd3's
metrics.jsonl (learner statuses, time from the run's first status) or the
PyTorch reference's (t_s); the first time it reaches --threshold; and the
final evaluation's success (eval.json: 200 episodes, seed 1). Writes OUT.csv
(one row per run), OUT.md (per arm and scenario: mean and spread over seeds)
and OUT_<scenario>.png (mean over seeds, band min to max) with
dtd3.plot_lines."""
import argparse
import csv
import json
import os
import re
import statistics
import sys

import dtd3


def curve(run):
    points, first = [], None
    for line in open(os.path.join(run, "metrics.jsonl")):
        line = line.strip()
        if not line:
            continue
        r = json.loads(line)
        if "t_s" in r:  # the PyTorch reference
            points.append((r["t_s"], r["success_rate"], r["episodes"]))
            continue
        t = r["time_ns"] * 1e-9
        first = t if first is None else min(first, t)
        if r["role"] == "learner":
            s = r["status"]
            points.append((t, s.get("success_rate", 0.0), s.get("episodes", 0)))
    if first is not None:
        points = [(t - first, s, e) for t, s, e in points]
    return sorted(points)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("runs")
    ap.add_argument("--threshold", type=float, default=0.9)
    ap.add_argument("--min-episodes", type=int, default=100)
    ap.add_argument("--out", default="docs/results/side_by_side")
    a = ap.parse_args()
    rows, curves = [], {}
    for name in sorted(os.listdir(a.runs)):
        m = re.fullmatch(r"(.+)_(s\d+d\d+)_s(\d+)", name)
        run = os.path.join(a.runs, name)
        if not m or not os.path.exists(os.path.join(run, "metrics.jsonl")):
            continue
        arm, scenario, seed = m.group(1), m.group(2), int(m.group(3))
        pts = curve(run)
        reached = next((t for t, s, e in pts if e >= a.min_episodes and s >= a.threshold), None)
        ev = json.load(open(os.path.join(run, "eval.json"))) if os.path.exists(os.path.join(run, "eval.json")) else {}
        rows.append({"arm": arm, "scenario": scenario, "seed": seed, "wall_s": round(pts[-1][0], 1) if pts else 0,
                     "time_to_threshold_s": round(reached, 1) if reached is not None else "",
                     "final_train_success": round(pts[-1][1], 3) if pts else "",
                     "eval_success": ev.get("success_rate", ""), "eval_mean_cost": ev.get("mean_cost", "")})
        curves.setdefault(scenario, {}).setdefault(arm, []).append(pts)
    if not rows:
        print(f"side_by_side_summary: no runs in {a.runs}", file=sys.stderr)
        return 2
    os.makedirs(os.path.dirname(a.out) or ".", exist_ok=True)
    with open(a.out + ".csv", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)

    def spread(values):
        values = [v for v in values if v != ""]
        if not values:
            return "-"
        if len(values) == 1:
            return f"{values[0]:.3g}"
        return f"{statistics.mean(values):.3g} (sd {statistics.stdev(values):.2g})"

    lines = [f"| scenario | arm | seeds | time to {a.threshold} training success (s) | reached in | "
             "eval success after the budget | eval mean cost |", "|---|---|---|---|---|---|---|"]
    for (scenario, arm) in sorted({(r["scenario"], r["arm"]) for r in rows}):
        rs = [r for r in rows if r["scenario"] == scenario and r["arm"] == arm]
        reached = [r["time_to_threshold_s"] for r in rs]
        lines.append(f"| {scenario} | {arm} | {len(rs)} | {spread(reached)} | "
                     f"{sum(x != '' for x in reached)} of {len(rs)} | {spread([r['eval_success'] for r in rs])} | "
                     f"{spread([r['eval_mean_cost'] for r in rs])} |")
    open(a.out + ".md", "w").write("\n".join(lines) + "\n")
    print("\n".join(lines))
    for scenario, arms in curves.items():
        series = []
        for arm, runs in sorted(arms.items()):
            end = min(p[-1][0] for p in runs if p)
            grid = [end * i / 60 for i in range(61)]
            at = [[next((s for t, s, e in reversed(p) if t <= g), 0.0) for g in grid] for p in runs]
            series.append({"label": f"{arm} ({len(runs)} seeds)", "x": grid,
                           "y": [statistics.mean(c) for c in zip(*at)], "band_low": [min(c) for c in zip(*at)],
                           "band_high": [max(c) for c in zip(*at)]})
        dtd3.plot_lines(f"{a.out}_{scenario}.png", series, title=f"{scenario}: training success against wall time",
                        x_label="wall-clock s", y_label="success (last 100 episodes)", y_range=(0, 1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
