#!/usr/bin/env python3
"""The folder-level include graph of the tree (every .h/.cc, tests included)
and its two-way edges: folder A includes a header of folder B and B one of
A. Folders are common/<component> and the top-level components (actor,
learner, replay_server, app, tests, idl). Prints every two-way pair with one
include of each direction and exits 1 if there is any; --dot prints the
graph in Graphviz form instead.

    python3 deploy/check_includes.py [--dot]
"""
import os
import re
import sys
from collections import defaultdict

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
TOP = ["actor", "learner", "replay_server", "app", "common", "tests", "idl", "python", "examples"]
INCLUDE = re.compile(r'^\s*#\s*include\s+"([^"]+)"')


def folder(path):
    """common/dds/x.h -> common/dds; learner/bench/y.cc -> learner."""
    parts = path.split("/")
    if parts[0] == "common" and len(parts) > 2:
        return "/".join(parts[:2])
    return parts[0]


def main():
    edges = defaultdict(dict)  # from folder -> {to folder: "file -> include"}
    for top in TOP:
        for dirpath, _, files in os.walk(os.path.join(ROOT, top)):
            for name in files:
                if not name.endswith((".h", ".cc")):
                    continue
                path = os.path.relpath(os.path.join(dirpath, name), ROOT)
                src = folder(path)
                with open(os.path.join(ROOT, path), errors="replace") as f:
                    for line in f:
                        m = INCLUDE.match(line)
                        if not m or m.group(1).split("/")[0] not in TOP:
                            continue
                        dst = folder(m.group(1))
                        if dst != src:
                            edges[src].setdefault(dst, f"{path} -> {m.group(1)}")
    if "--dot" in sys.argv[1:]:
        print("digraph includes {")
        for a in sorted(edges):
            for b in sorted(edges[a]):
                print(f'  "{a}" -> "{b}";')
        print("}")
        return 0
    two_way = [(a, b) for a in sorted(edges) for b in sorted(edges[a]) if a < b and a in edges.get(b, {})]
    for a, b in two_way:
        print(f"two-way includes between {a} and {b}:\n  {edges[a][b]}\n  {edges[b][a]}")
    n = sum(len(v) for v in edges.values())
    print(f"check_includes: {len(edges)} folders, {n} edges, {len(two_way)} two-way")
    return 1 if two_way else 0


if __name__ == "__main__":
    sys.exit(main())
