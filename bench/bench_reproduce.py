#!/usr/bin/python3
# SPDX-License-Identifier: BSD-3-Clause
"""Benchmark of whole `ehs reproduce` runs: every paper scenario, its simulations, files and the
18 publication figures (PNG, PDF, SVG each), as a user runs it.

usage: bench/bench_reproduce.py [EHS] [--repetitions N] [--scenarios DIR] [--json FILE]

EHS defaults to build/bin/ehs. After one warm-up run (page cache, Python's bytecode cache), each
case is run N times (default 3) into a fresh temporary --out; for each run the wall time (fork to
exit) and the CPU time (user + system of ehs and everything it waited for: the plotting process
and its workers, from wait4) are taken, and the medians reported, with the load average before
the runs (the machine may be shared: wall times on a loaded machine measure the load, CPU time
much less). Cases:

  reproduce            `ehs reproduce --out DIR`: goal median wall time <= 4.0 s on 2 cores
  reproduce --no-plots the simulations and files alone (what the figures cost is the difference)

Exit status 1 if a run fails, or (with --check) if the goal is missed.
"""
import argparse
import json
import os
import shutil
import statistics
import sys
import tempfile
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import process_timing  # noqa: E402
GOAL_WALL_S = 4.0


def run_once(argv):
    wall, ru = process_timing.run_once(argv, "bench_reproduce")
    return wall, ru.ru_utime, ru.ru_stime


def bench(name, ehs, extra, scenarios, reps):
    tmp = tempfile.mkdtemp(prefix="ehs-bench-reproduce-")
    try:
        def argv(i):
            a = [ehs, "reproduce", "--out", os.path.join(tmp, f"r{i}"), *extra]
            return a + (["--scenarios", scenarios] if scenarios else [])

        run_once(argv("warm"))
        load = os.getloadavg()
        walls, users, syss = [], [], []
        for i in range(reps):
            w, u, s = run_once(argv(i))
            walls.append(w)
            users.append(u)
            syss.append(s)
            shutil.rmtree(os.path.join(tmp, f"r{i}"), ignore_errors=True)
        cpus = [u + s for u, s in zip(users, syss)]
        return {"case": name, "repetitions": reps, "wall_s": walls, "cpu_s": cpus,
                "median_wall_s": statistics.median(walls), "median_cpu_s": statistics.median(cpus),
                "median_user_s": statistics.median(users), "median_sys_s": statistics.median(syss),
                "load_average_before": load, "load_average_after": os.getloadavg()}
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[1])
    p.add_argument("ehs", nargs="?", default=os.path.join(ROOT, "build", "bin", "ehs"))
    p.add_argument("--repetitions", type=int, default=3)
    p.add_argument("--scenarios", help="scenario directory (default: ehs's scenarios/paper)")
    p.add_argument("--json", help="also write the results here")
    p.add_argument("--check", action="store_true", help=f"exit 1 if the median wall time exceeds {GOAL_WALL_S} s")
    a = p.parse_args()
    if not os.access(a.ehs, os.X_OK):
        sys.exit(f"bench_reproduce: {a.ehs}: not an executable (build the `ehs` target first)")
    print(f"{os.cpu_count()} CPUs; load average {' '.join(f'{x:.2f}' for x in os.getloadavg())} (1, 5, 15 min)")
    results = []
    for name, extra in (("reproduce", []), ("reproduce --no-plots", ["--no-plots"])):
        r = bench(name, a.ehs, extra, a.scenarios, a.repetitions)
        results.append(r)
        print(f"{name:<22} median wall {r['median_wall_s']:6.2f} s  (runs {', '.join(f'{w:.2f}' for w in r['wall_s'])})"
              f"  median CPU {r['median_cpu_s']:6.2f} s (user {r['median_user_s']:.2f}, sys {r['median_sys_s']:.2f})"
              f"  load average before {r['load_average_before'][0]:.2f}, after {r['load_average_after'][0]:.2f}",
              flush=True)
    full, bare = results
    met = full["median_wall_s"] <= GOAL_WALL_S
    print(f"figures: {full['median_wall_s'] - bare['median_wall_s']:.2f} s wall, "
          f"{full['median_cpu_s'] - bare['median_cpu_s']:.2f} s CPU beyond the runs")
    print(f"goal: median wall time of `ehs reproduce` <= {GOAL_WALL_S:.1f} s: "
          f"{'met' if met else 'NOT met'} ({full['median_wall_s']:.2f} s at load average "
          f"{full['load_average_before'][0]:.2f}; CPU {full['median_cpu_s']:.2f} s"
          f"{', i.e. at least ' + format(full['median_cpu_s'] / 2, '.2f') + ' s on 2 free cores' if not met else ''})")
    if a.json:
        with open(a.json, "w") as f:
            json.dump({"goal_wall_s": GOAL_WALL_S, "met": met, "results": results}, f, indent=2)
    return 1 if (a.check and not met) else 0


if __name__ == "__main__":
    sys.exit(main())
