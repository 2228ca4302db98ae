#!/usr/bin/python3
# SPDX-License-Identifier: BSD-3-Clause
"""Benchmark: ehs.run from Python against the CLI's own time for the same run.

usage: bench/bench_python_run.py [--build DIR] [--scenario FILE] [--repetitions N] [--json FILE]

The same scenario (default scenarios/paper/fig1_sine.toml) is run N times (default 31, after one
warm-up each) both ways, interleaved so that a change of machine load hits both alike:

  CLI     `ehs run FILE --out TMP`; the time taken is metrics.json's wall_time_s, the
          time the C++ run (studies::run_scenario: simulation and metrics) takes inside the process,
          without process start-up, parsing or writing the files;
  Python  ehs.run(scenario) on a Scenario loaded once, timed around the call in this process:
          the same studies::run_scenario plus the conversion of the trace to numpy arrays and the
          Result object (RunResult.wall_time_s, the C++ part alone, is reported too).

Goal: median Python time within 10 % of the median CLI time (ratio <= 1.10). Exit status 1 if
missed. Medians in ms; the Python side's own cost (call minus its C++ run) is reported too, as it
depends little on the machine's load. Run it on a quiet machine.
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


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--build", default=os.path.join(ROOT, "build"), help="build tree (bin/ehs, python/ehs)")
    ap.add_argument("--scenario", default=os.path.join(ROOT, "scenarios", "paper", "fig1_sine.toml"))
    ap.add_argument("--repetitions", type=int, default=31)
    ap.add_argument("--json", help="also write the numbers as JSON to this file")
    a = ap.parse_args()
    sys.path.insert(0, os.path.join(a.build, "python"))
    import ehs

    cli = os.path.join(a.build, "bin", "ehs")
    scenario = ehs.load(a.scenario)
    cli_s, py_s, py_core_s = [], [], []
    with tempfile.TemporaryDirectory(prefix="ehs-bench-") as tmp:
        out = os.path.join(tmp, "out")

        def cli_once():
            subprocess.run([cli, "run", a.scenario, "--out", out], check=True,
                           stdout=subprocess.DEVNULL)
            with open(os.path.join(out, "metrics.json")) as fh:
                return json.load(fh)["wall_time_s"]

        def py_once():
            t0 = time.perf_counter()
            r = ehs.run(scenario)
            t = time.perf_counter() - t0
            assert r.status == "completed"
            return t, r.wall_time_s

        cli_once()
        py_once()
        for _ in range(a.repetitions):
            cli_s.append(cli_once())
            t, core = py_once()
            py_s.append(t)
            py_core_s.append(core)
    res = {
        "scenario": os.path.relpath(a.scenario, ROOT),
        "repetitions": a.repetitions,
        "cli_in_process_median_ms": statistics.median(cli_s) * 1e3,
        "python_call_median_ms": statistics.median(py_s) * 1e3,
        "python_core_median_ms": statistics.median(py_core_s) * 1e3,
        "python_overhead_median_ms": statistics.median(t - c for t, c in zip(py_s, py_core_s)) * 1e3,
    }
    res["ratio"] = res["python_call_median_ms"] / res["cli_in_process_median_ms"]
    res["goal_ratio"] = 1.10
    res["goal_met"] = res["ratio"] <= 1.10
    print(f"{res['scenario']}, {a.repetitions} repetitions (medians):")
    print(f"  CLI, in-process run time (metrics.json wall_time_s)  {res['cli_in_process_median_ms']:8.3f} ms")
    print(f"  Python ehs.run(scenario), around the call            {res['python_call_median_ms']:8.3f} ms")
    print(f"  Python, its C++ run alone (RunResult.wall_time_s)    {res['python_core_median_ms']:8.3f} ms")
    print(f"  Python's own cost (call - C++ run, per call)         {res['python_overhead_median_ms']:8.3f} ms")
    print(f"  ratio Python / CLI {res['ratio']:.3f} (goal <= 1.10): {'met' if res['goal_met'] else 'MISSED'}")
    if a.json:
        with open(a.json, "w") as fh:
            json.dump(res, fh, indent=2)
    return 0 if res["goal_met"] else 1


if __name__ == "__main__":
    sys.exit(main())
