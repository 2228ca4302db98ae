#!/usr/bin/python3
# SPDX-License-Identifier: BSD-3-Clause
"""Runs one example (examples/python) as a test: tests/python/python_examples.cmake.

usage: run_example.py --source SRC --out DIR [--expect FILE]... [--rows FILE=N]... -- COMMAND...

DIR is emptied first; COMMAND must exit 0, write every expected FILE (non-empty) into DIR, CSVs
with --rows exactly N data rows, and leave examples/python of the source tree as it was (the
examples write to their output directory only).
"""
import argparse
import csv
import os
import shutil
import subprocess
import sys


def listing(d):
    return sorted(os.path.relpath(os.path.join(r, f), d) for r, dirs, files in os.walk(d)
                  for f in files if "__pycache__" not in r)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--source", required=True)
    ap.add_argument("--out", required=True)
    ap.add_argument("--expect", action="append", default=[])
    ap.add_argument("--rows", action="append", default=[])
    ap.add_argument("command", nargs=argparse.REMAINDER)
    a = ap.parse_args()
    cmd = a.command[1:] if a.command[:1] == ["--"] else a.command
    shutil.rmtree(a.out, ignore_errors=True)
    os.makedirs(a.out)
    examples = os.path.join(a.source, "examples", "python")
    before = listing(examples)
    p = subprocess.run(cmd, capture_output=True, text=True)
    sys.stdout.write(p.stdout)
    sys.stderr.write(p.stderr)
    problems = []
    if p.returncode != 0:
        problems.append(f"exit status {p.returncode}")
    for f in a.expect:
        path = os.path.join(a.out, f)
        if not os.path.isfile(path) or os.path.getsize(path) == 0:
            problems.append(f"{f}: missing or empty in {a.out}")
    for spec in a.rows:
        f, n = spec.rsplit("=", 1)
        path = os.path.join(a.out, f)
        if os.path.isfile(path):
            with open(path, newline="") as fh:
                rows = list(csv.reader(fh))
            if len(rows) - 1 != int(n):
                problems.append(f"{f}: {len(rows) - 1} rows, expected {n}")
    after = listing(examples)
    if after != before:
        problems.append(f"wrote into the source tree: {sorted(set(after) ^ set(before))}")
    for pr in problems:
        print("FAIL:", pr)
    print(f"{len(a.expect) + len(a.rows) + 2 - len(problems)} passed, {len(problems)} failed")
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
