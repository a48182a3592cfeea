#!/usr/bin/env python3
"""One short line per benchmark JSON line of a bench_readme.sh directory
(docs/results/bench/<commit>/*.jsonl): the metric, its value and the fields
that tell the cases apart, to write the README's rows from.

  bench_summary.py docs/results/bench/<commit> [FILE_SUBSTRING ...]"""
import json
import os
import sys

KEYS = ("agent", "reference", "transport", "actors", "subscribers", "signed", "secure", "obs", "batch", "threads",
        "num_envs", "k", "scenario", "sampler", "capacity", "teacher_fraction", "sampled_items_per_s",
        "sample_rate_asked", "ratio", "replay_cores", "writers_cores", "zero_loss", "min", "max", "reps",
        "transport_p50", "transport_p99", "sgemm_fraction", "cpu_updates_per_s", "blas_core", "rss_mb",
        "rss_per_actor_mb", "updates_per_s", "busy", "weights_latency_p50_ms", "weights_latency_p99_ms",
        "offered_transitions_per_s", "replay_cpu_s_per_1k", "replay_cpu_fraction", "status", "reason")


def short(v):
    if isinstance(v, float):
        return "%.4g" % v
    return str(v)


def main():
    if len(sys.argv) < 2:
        print(__doc__)
        return 2
    d = sys.argv[1]
    wanted = sys.argv[2:]
    for name in sorted(os.listdir(d)):
        if not name.endswith(".jsonl") or (wanted and not any(w in name for w in wanted)):
            continue
        print("==", name)
        for line in open(os.path.join(d, name)):
            line = line.strip()
            if not line.startswith("{"):
                continue
            r = json.loads(line)
            extra = " ".join("%s=%s" % (k, short(r[k])) for k in KEYS if k in r and r[k] is not None)
            print("  %s %s %s %s" % (r.get("metric"), short(r.get("value")), r.get("unit", ""), extra))
    return 0


if __name__ == "__main__":
    sys.exit(main())
