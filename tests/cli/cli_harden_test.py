#!/usr/bin/python3
# SPDX-License-Identifier: BSD-3-Clause
"""Hardening of the ehs command line: hostile inputs end with exit 2 (bad input, known before the
run) or 3 (run stopped by a budget) within seconds, with a message naming the key, and leave an
earlier result in --out untouched. Usage: cli_harden_test.py EHS_BINARY SOURCE_DIR."""
import os
import shutil
import subprocess
import sys
import tempfile
import time
import unittest

EHS = None
SRC = None
FAST_S = 20.0  # every case here must end well within this


def scenario(name):
    return os.path.join(SRC, "scenarios", "paper", name + ".toml")


class Harden(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.mkdtemp(prefix="ehs-harden-")
        self.outdir = os.path.join(self.tmp, "out")
        os.makedirs(self.outdir)
        with open(os.path.join(self.outdir, "trace.csv"), "w") as f:
            f.write("earlier result\n")

    def tearDown(self):
        shutil.rmtree(self.tmp, ignore_errors=True)

    def ehs(self, *args):
        t0 = time.monotonic()
        r = subprocess.run([EHS, *args], capture_output=True, text=True, timeout=120)
        r.wall = time.monotonic() - t0
        return r

    def assert_refused(self, rc, args, *parts):
        """Runs `ehs ARGS --out OUT`; expects exit rc, a message with every part, within FAST_S,
        and the earlier result in OUT untouched."""
        r = self.ehs(*args, "--out", self.outdir)
        self.assertEqual(r.returncode, rc, f"{args}: {r.stderr}{r.stdout}")
        for p in parts:
            self.assertIn(p, r.stderr, args)
        self.assertLess(r.wall, FAST_S, args)
        self.assertEqual(sorted(os.listdir(self.outdir)), ["trace.csv"])
        with open(os.path.join(self.outdir, "trace.csv")) as f:
            self.assertEqual(f.read(), "earlier result\n")
        return r

    # Nesting depth and size, before parsing.
    def test_deep_table_header_is_refused_not_a_crash(self):
        path = os.path.join(self.tmp, "deep.toml")
        with open(path, "w") as f:
            f.write("[" + "a." * 50000 + "a]\n")
        self.assert_refused(2, ["run", path], "deep.toml:1: nesting deeper than 16 levels")

    def test_deep_dotted_key_is_refused_not_a_crash(self):
        path = os.path.join(self.tmp, "dotted.toml")
        with open(path, "w") as f:
            f.write("[sim]\nduration_s = 1.0\n" + "a." * 50000 + "a = 1\n")
        self.assert_refused(2, ["run", path], "dotted.toml:3: nesting deeper")

    def test_deep_header_without_leaf_is_refused(self):
        path = os.path.join(self.tmp, "noleaf.toml")
        with open(path, "w") as f:
            f.write("[" + "a." * 20000 + "a]")
        self.assert_refused(2, ["run", path], "nesting deeper")

    def test_deep_value_through_set_is_refused(self):
        self.assert_refused(2, ["run", scenario("fig1_sine"), "--set", "controller.k4=" + "[" * 2000 + "]" * 2000],
                            "--set controller.k4")
        self.assert_refused(2, ["run", scenario("fig1_sine"), "--set", "controller.k4={" + "a." * 50000 + "a=1}"],
                            "--set controller.k4")

    def test_set_value_with_a_table_header_is_refused(self):
        self.assert_refused(2, ["run", scenario("fig1_sine"), "--set", "controller.k4=0\n[plant]\nm = 1e-300"],
                            "--set controller.k4: the value must be one line")
        self.assert_refused(2, ["run", scenario("fig1_sine"), "--set", "scenario.description=x\n[plant]\nm = 1"],
                            "--set scenario.description: the value must be one line")

    # Derived quantities: sample counts and trace rows, refused before the run.
    def test_sample_count_overflow_is_refused(self):
        self.assert_refused(2, ["run", scenario("experiment_1khz"), "--set", "axis.sample_time_s=1e-300"],
                            "axis.sample_time_s:", "must be in [1e-06, 1]")
        self.assert_refused(2, ["run", scenario("experiment_1khz"), "--set", "sim.duration_s=1e300"],
                            "axis.sample_time_s:", "sim.duration_s", "sim.max_trace_rows")

    def test_trace_size_is_refused_not_bad_alloc(self):
        self.assert_refused(2, ["run", scenario("fig1_sine"), "--set", "sim.duration_s=1e9"],
                            "sim.output_interval_s:", "trace rows", "sim.max_trace_rows")
        r = self.assert_refused(2, ["run", scenario("fig1_sine"), "--set", "sim.output_interval_s=1e-9"],
                                "sim.output_interval_s:", "4e+09 trace rows")
        self.assertNotIn("bad_alloc", r.stderr)

    # Budgets: runs that would never finish stop with exit 3 naming the key.
    def test_stiff_leakage_stops_on_the_step_budget(self):
        self.assert_refused(3, ["run", scenario("table2"), "--set", "plant.Cil=1e-3", "--set", "sim.duration_s=0.05"],
                            "integrator step budget spent", "sim.max_steps_per_s")

    def test_compare_where_every_controller_stops_exits_3(self):
        # The comparison is written (each row says why it stopped), but a run that went badly is not exit 0.
        out = os.path.join(self.tmp, "cmp_all_stopped")
        r = self.ehs("compare", scenario("table2"), "--set", "plant.Cil=1e-3", "--set", "sim.duration_s=0.05",
                     "--controllers", "proposed,pid", "--no-plots", "--out", out)
        self.assertEqual(r.returncode, 3, r.stderr + r.stdout)
        self.assertIn("every controller stopped", r.stderr)
        self.assertTrue(os.path.exists(os.path.join(out, "comparison.md")))

    def test_stiff_continuous_run_stops_on_the_step_budget(self):
        self.assert_refused(3, ["run", scenario("fig3_fast_sine"), "--set", "plant.Cil=1e-3", "--set",
                                "sim.integrator=\"dopri5\"", "--set", "sim.duration_s=0.5"],
                            "integrator step budget spent", "sim.max_steps_per_s")

    def test_wall_time_budget(self):
        self.assert_refused(3, ["run", scenario("fig3_fast_sine"), "--set", "plant.Cil=1e-3", "--set",
                                "sim.integrator=\"dopri5\"", "--set", "sim.max_steps_per_s=1e12", "--set",
                                "sim.max_wall_time_s=0.5"],
                            "wall-time budget spent", "sim.max_wall_time_s = 0.5 s")

    def test_implausible_values_are_refused_by_name(self):
        for key, value, part in [("friction.fc", "1e308", "friction.fc = 1e+308 N is implausible"),
                                 ("friction.tanh_slope", "1e308", "friction.tanh_slope = 1e+308 s/m is implausible"),
                                 ("uncertainty.k", "5e57", "uncertainty.k: 5e+57 is implausible")]:
            self.assert_refused(2, ["run", scenario("fig3_fast_sine"), "--set", f"{key}={value}"], part)

    # Joint plausibility.
    def test_reference_beyond_the_stroke(self):
        self.assert_refused(2, ["run", scenario("fig1_sine"), "--set", "reference.offset_m=0.03"],
                            "reference.amplitude_m, reference.offset_m", "axis.stroke_m")

    def test_sample_time_longer_than_the_run(self):
        self.assert_refused(2, ["run", scenario("experiment_1khz"), "--set", "axis.sample_time_s=5"],
                            "axis.sample_time_s", "sim.duration_s")

    def test_rated_current_that_cannot_track(self):
        self.assert_refused(2, ["run", scenario("experiment_1khz_fast"), "--set", "axis.rated_current_mA=20"],
                            "axis.rated_current_mA = 20 mA cannot track the reference")

    def test_load_beyond_the_supply_pressure(self):
        self.assert_refused(2, ["run", scenario("fig1_sine"), "--set", "load.value_N=6000"],
                            "load.value_N", "at or beyond", "plant.Ps")

    # The command line itself.
    def test_unknown_command_is_named(self):
        r = self.ehs("runn", scenario("fig1_sine"), "--out", self.outdir)
        self.assertEqual(r.returncode, 2)
        self.assertIn("unknown command 'runn'", r.stderr)
        self.assertIn("did you mean 'run'", r.stderr)
        r = self.ehs("--bogus")
        self.assertEqual(r.returncode, 2)
        self.assertIn("unknown option '--bogus'", r.stderr)
        self.assertEqual(self.ehs("--version").returncode, 0)

    def test_shipped_scenarios_still_load(self):
        for d in ("paper",):
            for n in sorted(os.listdir(os.path.join(SRC, "scenarios", d))):
                if not n.endswith(".toml"):
                    continue
                # A sampled run needs at least one sample: shorten to one second at most.
                r = self.ehs("run", os.path.join(SRC, "scenarios", d, n), "--set", "sim.duration_s=0.5",
                             "--out", os.path.join(self.tmp, n))
                self.assertEqual(r.returncode, 0, f"{n}: {r.stderr}")


if __name__ == "__main__":
    EHS, SRC = sys.argv[1], sys.argv[2]
    unittest.main(argv=[sys.argv[0], "-v"])
