#!/usr/bin/env python3
"""Checks that the documents name only what exists.

Every `backticked` token of README.md and docs/*.md (docs/results/ too) that
looks like a repository path must exist (a glob must match something), and
every setting (`agent.lagrange.cost_limit`) must name fields of
idl/config.proto, and every CamelCase identifier (a C++ class or function: `BuildPerceptionFrontEnd`,
`dds::TypedWriter`) must occur in the source tree. Tokens that name things of
a run (runs/..., /tmp/..., placeholders in capitals or <angle brackets>) are
not paths of the repository and are skipped.

  deploy/check_docs.py            check, print each miss as FILE:LINE: token, exit 1 on any
  deploy/check_docs.py --list     also print what was checked
"""
import glob
import os
import re
import sys

ROOT = os.path.normpath(os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
SOURCE_DIRS = ["actor", "app", "common", "deploy", "examples", "idl", "learner", "python", "replay_server", "tests", ".ci"]
SOURCE_EXT = (".h", ".cc", ".proto", ".idl", ".py", ".sh", ".txt", ".textproto", ".cmake")
TOP_DIRS = SOURCE_DIRS + ["docs", "README.md", "CMakeLists.txt", ".ci"]
# Path prefixes of what a run or a machine makes, not the repository.
NOT_REPO = ("runs/", "/", "~", "build", "$", "http", "../", "out/", "plots/", "logs/", "checkpoint")


def documents():
    docs = [os.path.join(ROOT, "README.md")]
    for dirpath, _, files in os.walk(os.path.join(ROOT, "docs")):
        docs += [os.path.join(dirpath, f) for f in files if f.endswith(".md")]
    return sorted(docs)


def source_text():
    chunks = []
    for d in SOURCE_DIRS:
        for dirpath, _, files in os.walk(os.path.join(ROOT, d)):
            for f in files:
                if f.endswith(SOURCE_EXT) or f in ("CMakeLists.txt", "run"):
                    with open(os.path.join(dirpath, f), errors="replace") as fh:
                        chunks.append(fh.read())
    with open(os.path.join(ROOT, "CMakeLists.txt")) as fh:
        chunks.append(fh.read())
    return "\n".join(chunks)


def looks_like_path(tok):
    if " " in tok or tok.startswith(NOT_REPO) or "://" in tok:
        return False
    head = tok.split("/")[0]
    return "/" in tok and (head in TOP_DIRS or head.rstrip(":") in TOP_DIRS)


def path_exists(tok):
    tok = tok.split(":")[0].rstrip(",.;")  # file:line, trailing punctuation
    tok = re.sub(r"\{[^}]*\}", "*", tok)   # a/{b,c}.h -> a/*.h
    if re.search(r"[A-Z]{3,}|<|\.\.\.", tok) and not os.path.exists(os.path.join(ROOT, tok)):
        return True  # a placeholder (NAME, <dir>, ...), not a file
    if any(c in tok for c in "*?["):
        return bool(glob.glob(os.path.join(ROOT, tok)))
    # `app/monitor_table`: a component named without its extension.
    return os.path.exists(os.path.join(ROOT, tok)) or bool(glob.glob(os.path.join(ROOT, tok) + ".*"))


IDENT = re.compile(r"^(?:[a-z_]+::)*((?:[A-Z][A-Za-z0-9]*::)?[A-Z][a-z0-9]+(?:[A-Z][A-Za-z0-9]*)+)(?:\(.*\))?$")
FILE_SUFFIXES = {"h", "cc", "sh", "md", "py", "txt", "json", "jsonl", "csv", "png", "textproto", "tmp", "refused"}
# A setting: `agent.lagrange.cost_limit`, `--set actor.teacher_fraction=1`.
SETTING = re.compile(r"^(?:--set )?([a-z_]+(?:\.[a-z_0-9]+)+)(?:=\S*)?$")


def config_fields():
    with open(os.path.join(ROOT, "idl", "config.proto")) as fh:
        proto = fh.read()
    fields = set(re.findall(r"^\s*(?:optional|repeated)\s+[\w.]+\s+(\w+)\s*=", proto, re.M))
    tops = set(re.findall(r"^\s*(?:optional|repeated)\s+\w+Config\s+(\w+)\s*=", proto, re.M))
    return fields, tops


def main():
    listing = "--list" in sys.argv
    src = source_text()
    fields, tops = config_fields()
    misses = 0
    checked = 0
    for doc in documents():
        rel = os.path.relpath(doc, ROOT)
        with open(doc) as fh:
            in_code = False
            for lineno, line in enumerate(fh, 1):
                if line.lstrip().startswith("```"):
                    in_code = not in_code
                    continue
                if in_code:
                    continue
                for tok in re.findall(r"`([^`\n]+)`", line):
                    tok = tok.strip()
                    ok = True
                    if looks_like_path(tok):
                        ok = path_exists(tok)
                    elif (SETTING.match(tok) and SETTING.match(tok).group(1).split(".")[0] in tops
                          and SETTING.match(tok).group(1).split(".")[-1] not in FILE_SUFFIXES):
                        ok = all(part in fields for part in SETTING.match(tok).group(1).split("."))
                    else:
                        m = IDENT.match(tok)
                        if not m:
                            continue
                        ok = all(re.search(r"\b" + re.escape(part) + r"\b", src) is not None
                                 for part in m.group(1).split("::"))
                    checked += 1
                    if listing:
                        print(f"{'ok  ' if ok else 'MISS'} {rel}:{lineno}: {tok}")
                    if not ok:
                        misses += 1
                        if not listing:
                            print(f"{rel}:{lineno}: `{tok}` names nothing in the repository")
    print(f"check_docs: {checked} names checked in {len(documents())} documents, {misses} missing")
    return 1 if misses else 0


if __name__ == "__main__":
    sys.exit(main())
