#!/usr/bin/env python3
"""The side-by-side table and plot from deploy/experiments/side_by_side.sh's runs.

  side_by_side_summary.py RUNS_DIR [--threshold 0.9] [--out docs/results/side_by_side]

For every run directory <arm>_<scenario>_s<seed>: the training success rate
(the last 100 training episodes) against wall-clock seconds, from dtd3's
metrics.jsonl (learner statuses, time from the run's first status) or the
PyTorch reference's (t_s); the first time it reaches the scenario's
threshold with a window of episodes that all began after the warm-up (the
warm-up planner's or random flights do not count: dtd3's actors fly the APF
for their first actor.warmup_steps, the reference flies uniform actions for
10,000 steps); and the final evaluation's success (eval.json: 200 episodes,
seed 1). Writes OUT.csv (one row per run), OUT.md (per arm and scenario:
mean and spread over seeds) and OUT_<scenario>.png (mean over seeds, band
min to max) with dtd3.plot_lines.

--threshold is one value for every scenario or SCENARIO=VALUE pairs
separated by commas (default s1d1=0.9,s3d4=0.7, any other scenario 0.9)."""
import argparse
import csv
import json
import os
import re
import statistics
import sys

import dtd3


def warmup_steps(run):
    """actor.warmup_steps of a dtd3 run (its resolved config lists what differs from the default, 10,000)."""
    path = os.path.join(run, "config.textproto")
    m = re.search(r"warmup_steps:\s*(\d+)", open(path).read()) if os.path.exists(path) else None
    return int(m.group(1)) if m else 10_000


def volume(run):
    """(updates, env steps) at the end of a run: the learner's and the actors' last statuses, or the reference's."""
    updates, actor_steps = 0, {}
    for line in open(os.path.join(run, "metrics.jsonl")):
        if not line.strip():
            continue
        r = json.loads(line)
        if "t_s" in r:
            updates, actor_steps = r["updates"], {0: r["env_steps"]}
        elif r["role"] == "learner":
            updates = r["status"].get("updates", updates)
        elif r["role"] == "actor":
            actor_steps[r["id"]] = r["status"].get("env_steps", 0)
    return updates, sum(actor_steps.values())


def curve(run, actors=2):
    """[(t, success, episodes)] and the episode count when the warm-up of all `actors` had ended (None: it
    never did)."""
    points, first, warm_end, warm_episodes = [], None, None, None
    actor_done = {}  # dtd3 actor id -> time its warm-up ended
    actors_seen = set()
    steps = warmup_steps(run)
    for line in open(os.path.join(run, "metrics.jsonl")):
        line = line.strip()
        if not line:
            continue
        r = json.loads(line)
        if "t_s" in r:  # the PyTorch reference: 10,000 uniform steps
            points.append((r["t_s"], r["success_rate"], r["episodes"]))
            if warm_episodes is None and r["env_steps"] >= 10_000:
                warm_episodes = r["episodes"]
            continue
        t = r["time_ns"] * 1e-9
        first = t if first is None else min(first, t)
        if r["role"] == "actor":
            actors_seen.add(r["id"])
            if r["status"].get("env_steps", 0) >= steps:
                actor_done.setdefault(r["id"], t)
            if warm_end is None and actors_seen and set(actor_done) == actors_seen and len(actors_seen) >= actors:
                warm_end = max(actor_done.values())
        elif r["role"] == "learner":
            s = r["status"]
            points.append((t, s.get("success_rate", 0.0), s.get("episodes", 0)))
            if warm_end is not None and warm_episodes is None and t >= warm_end:
                warm_episodes = s.get("episodes", 0)
    if first is not None:
        points = [(t - first, s, e) for t, s, e in points]
    return sorted(points), warm_episodes


def thresholds(text):
    if "=" not in text:
        return {}, float(text)
    pairs = dict(p.split("=") for p in text.split(","))
    return {k: float(v) for k, v in pairs.items()}, 0.9


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("runs")
    ap.add_argument("--threshold", default="s1d1=0.9,s3d4=0.7")
    ap.add_argument("--window", type=int, default=100, help="the training success window, in episodes")
    ap.add_argument("--actors", type=int, default=2, help="actor processes of the dtd3 runs (side_by_side.sh: 2)")
    ap.add_argument("--out", default="docs/results/side_by_side")
    a = ap.parse_args()
    per_scenario, default_threshold = thresholds(a.threshold)
    rows, curves = [], {}
    for name in sorted(os.listdir(a.runs)):
        m = re.fullmatch(r"(.+)_(s\d+d\d+)_s(\d+)", name)
        run = os.path.join(a.runs, name)
        if not m or not os.path.exists(os.path.join(run, "metrics.jsonl")):
            continue
        arm, scenario, seed = m.group(1), m.group(2), int(m.group(3))
        pts, warm_episodes = curve(run, a.actors)
        threshold = per_scenario.get(scenario, default_threshold)
        reached = None if warm_episodes is None else next(
            (t for t, s, e in pts if e >= warm_episodes + a.window and s >= threshold), None)
        ev = json.load(open(os.path.join(run, "eval.json"))) if os.path.exists(os.path.join(run, "eval.json")) else {}
        updates, env_steps = volume(run)
        rows.append({"arm": arm, "scenario": scenario, "seed": seed, "wall_s": round(pts[-1][0], 1) if pts else 0,
                     "updates": updates, "env_steps": env_steps,
                     "threshold": threshold, "time_to_threshold_s": round(reached, 1) if reached is not None else "",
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

    lines = ["| scenario | arm | seeds | updates in the budget | env steps | threshold | "
             "time to it, training success (s) | reached in | eval success after the budget | eval mean cost |",
             "|---|---|---|---|---|---|---|---|---|---|"]
    for (scenario, arm) in sorted({(r["scenario"], r["arm"]) for r in rows}):
        rs = [r for r in rows if r["scenario"] == scenario and r["arm"] == arm]
        reached = [r["time_to_threshold_s"] for r in rs]
        lines.append(f"| {scenario} | {arm} | {len(rs)} | {statistics.mean(r['updates'] for r in rs):,.0f} | "
                     f"{statistics.mean(r['env_steps'] for r in rs):,.0f} | {rs[0]['threshold']} | {spread(reached)} | "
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
