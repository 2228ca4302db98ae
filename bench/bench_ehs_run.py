#!/usr/bin/python3
# SPDX-License-Identifier: BSD-3-Clause
"""Benchmark of WHOLE `ehs run` processes (start-up, parsing, simulation, writing, publication).

usage: bench/bench_ehs_run.py [EHS] [--repetitions N] [--json FILE]

EHS defaults to build/bin/ehs. Each case is run N times (default 21) after one warm-up run; for
each run the child's wall time (fork to exit), CPU time (user + system, from wait4) and peak
resident memory (ru_maxrss) are taken, and the medians reported. Goals (docs/outputs.md):

  fig1          scenarios/paper/fig1_sine.toml, whole process: median wall time <= 15 ms
  sampled 10 s  experiment_1khz.toml --set sim.duration_s=10  --set sim.output_interval_s=1
  sampled 40 s  ... duration 40 s
  sampled 160 s ... duration 160 s: peak memory the same as at 10 s (within 10 %): the trace is
                decimated and the metrics streamed, so memory does not grow with the duration

Run it on a quiet machine: wall times on a loaded one measure the load (CPU time less so).
Exit status 1 if a goal is missed.
"""
import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import process_timing  # noqa: E402


def run_once(argv):
    wall, ru = process_timing.run_once(argv, "bench_ehs_run")
    return wall, ru.ru_utime + ru.ru_stime, ru.ru_maxrss  # s, s, KiB (ru_maxrss: see max_rss_kib)


def max_rss_kib(argv):
    """Peak resident memory of the process, by GNU time (a small parent: a child forked from this
    Python would report Python's own peak, which the kernel carries across exec)."""
    r = subprocess.run(["/usr/bin/time", "-f", "%M", *argv], stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
                       text=True, check=True)
    return int(r.stderr.strip().splitlines()[-1])


def bench(name, argv, reps):
    run_once(argv)  # warm-up (page cache)
    walls, cpus = [], []
    for _ in range(reps):
        w, c, _ = run_once(argv)
        walls.append(w)
        cpus.append(c)
    rss = [max_rss_kib(argv) for _ in range(3)]
    r = {"case": name, "repetitions": reps, "median_wall_ms": statistics.median(walls) * 1e3,
         "min_wall_ms": min(walls) * 1e3, "median_cpu_ms": statistics.median(cpus) * 1e3,
         "median_max_rss_MB": statistics.median(rss) / 1024.0}
    print(f"{name:<16} wall median {r['median_wall_ms']:7.2f} ms (min {r['min_wall_ms']:7.2f})  "
          f"cpu median {r['median_cpu_ms']:7.2f} ms  max RSS median {r['median_max_rss_MB']:6.2f} MB", flush=True)
    return r


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("ehs", nargs="?", default=os.path.join(ROOT, "build", "bin", "ehs"))
    ap.add_argument("--repetitions", type=int, default=21)
    ap.add_argument("--json", help="write the results here")
    ap.add_argument("--only-fig1", action="store_true", help="only the fig1 case (and its goal)")
    a = ap.parse_args()
    ehs = os.path.abspath(a.ehs)
    out = tempfile.mkdtemp(prefix="ehs-bench-")
    scen = os.path.join(ROOT, "scenarios", "paper")
    results = [bench("fig1", [ehs, "run", os.path.join(scen, "fig1_sine.toml"), "--out", os.path.join(out, "fig1")],
                     a.repetitions)]
    for d in (() if a.only_fig1 else (10, 40, 160)):
        argv = [ehs, "run", os.path.join(scen, "experiment_1khz.toml"), "--set", f"sim.duration_s={d}",
                "--set", "sim.output_interval_s=1", "--out", os.path.join(out, f"sampled{d}")]
        results.append(bench(f"sampled {d} s", argv, max(3, a.repetitions // 4 if d == 160 else a.repetitions // 2)))
    ok = True
    if results[0]["median_wall_ms"] > 15.0:
        print(f"goal missed: fig1 median wall {results[0]['median_wall_ms']:.2f} ms > 15 ms")
        ok = False
    growth = results[-1]["median_max_rss_MB"] / results[1]["median_max_rss_MB"] if len(results) > 1 else 1.0
    if len(results) > 1:
        print(f"peak memory 160 s / 10 s: {growth:.3f}")
    if growth > 1.10:
        print("goal missed: memory grows with the duration")
        ok = False
    if a.json:
        with open(a.json, "w") as f:
            json.dump(results, f, indent=2)
    import shutil
    shutil.rmtree(out, ignore_errors=True)
    print(f"load average {os.getloadavg()[0]:.2f} {os.getloadavg()[1]:.2f} {os.getloadavg()[2]:.2f}")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
