#!/usr/bin/python3
# SPDX-License-Identifier: BSD-3-Clause
"""ehs replay: the scenario's controller over a logged sequence. Replaying the trace of an
`ehs run` of experiment_1khz (every sample written) reproduces the run's command u to the 10
significant digits it was printed with; bad logs are refused with exit 2 naming the line and
the column, leaving --out as it was. Usage: cli_replay_test.py EHS_BINARY SOURCE_DIR."""
import csv
import json
import os
import shutil
import subprocess
import sys
import tempfile
import unittest

EHS = None
SRC = None

TRACE_COLUMNS = ["--column", "time_s=t", "--column", "position_m=y", "--column", "current_mA=u"]


def scenario(name):
    return os.path.join(SRC, "scenarios", "paper", name + ".toml")


class Replay(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.mkdtemp(prefix="ehs-replay-")
        cls.run_dir = os.path.join(cls.tmp, "run")
        r = subprocess.run([EHS, "run", scenario("experiment_1khz"), "--out", cls.run_dir],
                           capture_output=True, text=True, timeout=300)
        assert r.returncode == 0, r.stderr
        cls.trace = os.path.join(cls.run_dir, "trace.csv")
        with open(cls.trace) as f:
            cls.trace_rows = list(csv.DictReader(f))

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.tmp, ignore_errors=True)

    def ehs(self, *args):
        return subprocess.run([EHS, *args], capture_output=True, text=True, timeout=300)

    def replay(self, log, out, *extra):
        return self.ehs("replay", log, "--scenario", scenario("experiment_1khz"), "--out", out, *extra)

    def read_replay(self, out):
        with open(os.path.join(out, "replay.csv")) as f:
            rows = list(csv.DictReader(f))
        with open(os.path.join(out, "summary.json")) as f:
            summary = json.load(f)
        with open(os.path.join(out, "replay.columns.json")) as f:
            columns = json.load(f)
        return rows, summary, columns

    def test_reproduces_the_runs_command(self):
        out = os.path.join(self.tmp, "exact")
        r = self.replay(self.trace, out, *TRACE_COLUMNS, "--adc", "--nominal-times")
        self.assertEqual(r.returncode, 0, r.stderr)
        rows, summary, columns = self.read_replay(out)
        # Every sample of the 4 s run at 1 kHz was written (output_interval_s = Ts).
        self.assertEqual(len(self.trace_rows), 4001)
        self.assertEqual(len(rows), len(self.trace_rows))
        self.assertEqual(summary["rows"], 4001)
        self.assertEqual(summary["status_counts"], {"ok": 4001})
        self.assertEqual([c["name"] for c in columns["columns"]], list(rows[0].keys()))
        worst = 0.0
        for a, b in zip(rows, self.trace_rows):
            u_log, u = float(b["u"]), float(a["command"])
            self.assertEqual(float(a["logged_command"]), u_log)
            # u was printed with 10 significant digits: within 1e-9 of its magnitude (the
            # printing alone allows 5e-10).
            self.assertLessEqual(abs(u - u_log), 1e-9 * abs(u_log) + 1e-300, f"t = {a['t']}")
            self.assertAlmostEqual(float(a["difference"]), u - u_log, delta=1e-15)
            self.assertEqual(float(a["setpoint"]), float(a["setpoint"]))  # finite
            worst = max(worst, abs(u - u_log) / max(abs(u_log), 1e-300))
        self.assertLessEqual(summary["logged_command"]["max_relative_difference"], 1e-9)
        print(f"replay of experiment_1khz: max |command - u| / |u| = {worst:.3g}")
        # The setpoint is the scenario's reference, as in the run (x1d, printed with 10 digits).
        for a, b in zip(rows[::97], self.trace_rows[::97]):
            self.assertAlmostEqual(float(a["setpoint"]), float(b["x1d"]), delta=1e-9 * abs(float(b["x1d"])) + 1e-15)

    def test_the_comparison_sees_a_different_controller(self):
        out = os.path.join(self.tmp, "other")
        r = self.ehs("replay", self.trace, "--scenario", scenario("experiment_1khz"), "--out", out,
                     "--set", "controller.k1=330", *TRACE_COLUMNS, "--adc", "--nominal-times")
        self.assertEqual(r.returncode, 0, r.stderr)
        _, summary, _ = self.read_replay(out)
        self.assertGreater(summary["logged_command"]["max_abs_difference_mA"], 1e-3)

    def test_without_the_trace_options_the_replay_is_close(self):
        out = os.path.join(self.tmp, "plain")
        r = self.replay(self.trace, out, *TRACE_COLUMNS)
        self.assertEqual(r.returncode, 0, r.stderr)
        _, summary, _ = self.read_replay(out)
        self.assertFalse(summary["adc"])
        # Close (within 1 % of the largest logged command), but not exact: the options matter.
        u_max = max(abs(float(r["u"])) for r in self.trace_rows)
        self.assertLess(summary["logged_command"]["max_abs_difference_mA"], 0.01 * u_max)
        self.assertGreater(summary["logged_command"]["max_abs_difference_mA"], 1e-6)

    def test_streamed_setpoint_log(self):
        log = os.path.join(self.tmp, "stream.csv")
        with open(log, "w") as f:
            f.write("time_s,position_m,setpoint_m\n")
            for k in range(300):
                f.write(f"{k * 1e-3},0.0,0.001\n")
        # A stepwise stream: the shaper (a finite reference.shaper_bandwidth_rad_s) is its option.
        out = os.path.join(self.tmp, "stream")
        r = self.replay(log, out, "--set", "reference.shaper_bandwidth_rad_s=100")
        self.assertEqual(r.returncode, 0, r.stderr)
        rows, summary, columns = self.read_replay(out)
        self.assertEqual(summary["setpoint"], "streamed")
        self.assertIsNone(summary["logged_command"])
        self.assertEqual(list(rows[0].keys()), ["t", "setpoint", "position", "command", "status"])
        sp = [float(r["setpoint"]) for r in rows]
        self.assertEqual(sp[0], 0.0)  # the shaper starts at the measured position
        self.assertTrue(all(b >= a - 1e-15 for a, b in zip(sp, sp[1:])))
        self.assertGreater(sp[-1], 0.0009)  # and reaches the streamed setpoint
        self.assertEqual(columns["columns"][3]["unit"], "mA")
        # The default, the cubic fit over the last 8 samples, starts from the measured position
        # too (docs/realtime-core.md, the fit's start): it moves to the stream without the step's
        # overshoot the fit alone would make, and hands over to the fit, which then gives the
        # streamed setpoint itself (no lag).
        out = os.path.join(self.tmp, "stream_fit")
        r = self.replay(log, out)
        self.assertEqual(r.returncode, 0, r.stderr)
        sp = [float(r["setpoint"]) for r in self.read_replay(out)[0]]
        self.assertEqual(sp[0], 0.0)
        self.assertTrue(all(b >= a - 1e-15 for a, b in zip(sp, sp[1:])), sp[:12])
        self.assertLessEqual(max(sp), 0.001 + 1e-15)
        self.assertTrue(all(abs(x - 0.001) < 1e-15 for x in sp[-50:]), sp[-50:])

    def test_replaces_an_earlier_result_as_a_whole(self):
        out = os.path.join(self.tmp, "again")
        os.makedirs(out)
        with open(os.path.join(out, "trace.csv"), "w") as f:
            f.write("earlier result\n")
        r = self.replay(self.trace, out, *TRACE_COLUMNS)
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertEqual(sorted(os.listdir(out)), ["replay.columns.json", "replay.csv", "summary.json"])
        r = self.replay(self.trace, out, *TRACE_COLUMNS)  # a replay result is an ehs result
        self.assertEqual(r.returncode, 0, r.stderr)

    def assert_refused(self, text, parts, *extra, log_name="bad.csv"):
        log = os.path.join(self.tmp, log_name)
        if text is not None:
            with open(log, "w") as f:
                f.write(text)
        out = os.path.join(self.tmp, "kept")
        os.makedirs(out, exist_ok=True)
        with open(os.path.join(out, "trace.csv"), "w") as f:
            f.write("earlier result\n")
        r = self.replay(log, out, *extra)
        self.assertEqual(r.returncode, 2, f"{r.stdout}\n{r.stderr}")
        for p in parts:
            self.assertIn(p, r.stderr)
        self.assertEqual(os.listdir(out), ["trace.csv"])  # --out untouched
        return r

    def test_bad_logs_are_refused(self):
        self.assert_refused("time_s,setpoint_m\n0,0\n", ["line 1", "'position_m' is missing"])
        self.assert_refused("t,y\n0,0\n", ["the required column 'yy' is missing", "--column position_m=yy"],
                            "--column", "time_s=t", "--column", "position_m=yy")
        self.assert_refused("time_s,position_m\n0,0\n0.001,abc\n", ["line 3", "column 'position_m'", "'abc' is not a number"])
        self.assert_refused("time_s,position_m\n0,0\n0.001,\n", ["line 3", "column 'position_m'", "is not a number"])
        self.assert_refused("time_s,position_m,current_mA\n0,0,1\n0.001,0,1x\n", ["line 3", "column 'current_mA'"])
        self.assert_refused("time_s,position_m\n0,0\n0.002,0\n0.001,0\n",
                            ["line 4", "column 'time_s'", "must increase strictly"])
        self.assert_refused("time_s,position_m\n0,0\n0,0\n", ["line 3", "must increase strictly"])
        self.assert_refused("time_s,position_m\n0,0\ninf,0\n", ["line 3", "must be finite"])
        self.assert_refused("time_s,position_m\n0,0\n0.001\n", ["line 3", "column 'position_m'", "missing"])
        self.assert_refused("time_s,position_m\n", ["no data row"])
        self.assert_refused("", ["is empty"])
        self.assert_refused(None, ["cannot be read"], log_name="does-not-exist.csv")
        self.assert_refused("time_s,position_m\n0,0\n", ["--column", "NAME=HEADER"], "--column", "speed=v")
        self.assert_refused("time_s,position_m\n0,0\n0.0004,0\n", ["--nominal-times", "sample instant"],
                            "--nominal-times")


if __name__ == "__main__":
    EHS, SRC = sys.argv[1], sys.argv[2]
    unittest.main(argv=[sys.argv[0], "-v"])
