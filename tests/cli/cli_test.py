#!/usr/bin/python3
# SPDX-License-Identifier: BSD-3-Clause
"""End-to-end tests of the ehs command line: usage cli_test.py EHS_BINARY SOURCE_DIR."""
import json
import os
import shutil
import subprocess
import sys
import tempfile
import unittest

EHS = None
SRC = None
REQUIRED_COLUMNS = ["t", "x1d", "x1", "x2", "x3", "u", "z1", "z2", "z3", "z4", "z1_hat", "z2_hat", "z3_hat",
                    "z4_hat", "k_d"]
REQUIRED_METRICS = ["peak_error_m", "steady_peak_error_m", "rms_error_m", "steady_rms_error_m",
                    "max_abs_current_mA"]


def ehs(*args):
    return subprocess.run([EHS, *args], capture_output=True, text=True, timeout=600)


def scenario(name):
    return os.path.join(SRC, "scenarios", "paper", name + ".toml")


class Cli(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.mkdtemp(prefix="ehs-cli-")

    def tearDown(self):
        shutil.rmtree(self.tmp, ignore_errors=True)

    def out(self, name):
        return os.path.join(self.tmp, name)

    def run_ok(self, *args):
        r = ehs(*args)
        self.assertEqual(r.returncode, 0, r.stderr)
        return r

    def metrics(self, d):
        with open(os.path.join(d, "metrics.json")) as f:
            return json.load(f)

    def assert_nothing_written(self, d):
        self.assertFalse(os.path.exists(d), f"{d} should not exist")
        self.assertEqual([n for n in os.listdir(self.tmp) if "staging" in n], [], "staging left behind")

    def test_run_writes_trace_metrics_and_resolved_scenario(self):
        d = self.out("fig1")
        self.run_ok("run", scenario("fig1_sine"), "--out", d)
        with open(os.path.join(d, "trace.csv")) as f:
            header = f.readline().strip().split(",")
            rows = f.readlines()
        for c in REQUIRED_COLUMNS:
            self.assertIn(c, header)
        self.assertEqual(len(rows), 4001)  # 4 s at 1 ms, both ends
        m = self.metrics(d)
        for k in REQUIRED_METRICS:
            self.assertIn(k, m)
        # fig1 steady peak error <= 5 um.
        self.assertLessEqual(m["steady_peak_error_m"], 5e-6)
        # The resolved scenario reproduces the run exactly.
        d2 = self.out("again")
        self.run_ok("run", os.path.join(d, "scenario.toml"), "--out", d2)
        with open(os.path.join(d, "trace.csv")) as a, open(os.path.join(d2, "trace.csv")) as b:
            self.assertEqual(a.read(), b.read())

    def test_nonlinear_gain_earns_its_place(self):
        with_gain, without = self.out("k4_1"), self.out("k4_0")
        self.run_ok("run", scenario("fig1_sine"), "--out", with_gain)
        self.run_ok("run", scenario("fig1_sine"), "--set", "controller.k4=0", "--out", without)
        self.assertGreater(self.metrics(without)["steady_peak_error_m"],
                           1.5 * self.metrics(with_gain)["steady_peak_error_m"])

    def test_fast_sine_below_0p1_percent(self):
        d = self.out("fig3")
        self.run_ok("run", scenario("fig3_fast_sine"), "--out", d)
        self.assertLess(self.metrics(d)["steady_peak_error_m"], 20e-6)

    def test_cvode_integrator_matches_dopri5(self):
        # sim.integrator = "cvode_bdf": same rows, steady peak error within 1 % of dopri5's, and the
        # resolved scenario records the choice.
        a, b = self.out("dopri5"), self.out("cvode")
        self.run_ok("run", scenario("fig1_sine"), "--set", "sim.integrator=dopri5", "--out", a)
        self.run_ok("run", scenario("fig1_sine"), "--set", "sim.integrator=cvode_bdf", "--out", b)
        with open(os.path.join(b, "trace.csv")) as f:
            self.assertEqual(len(f.readlines()), 4002)  # header + 4001 rows
        ea, eb = self.metrics(a)["steady_peak_error_m"], self.metrics(b)["steady_peak_error_m"]
        self.assertLess(abs(ea - eb), 0.01 * ea)
        with open(os.path.join(b, "scenario.toml")) as f:
            self.assertIn("integrator = 'cvode_bdf'", f.read())
        r = ehs("run", scenario("fig1_sine"), "--set", "sim.integrator=rk4", "--out", self.out("bad"))
        self.assertEqual(r.returncode, 2, r.stderr)
        self.assertIn("sim.integrator", r.stderr)
        self.assertIn("one of: dopri5, cvode_bdf", r.stderr)

    def test_experiment_1khz_targets(self):
        # The emulated 1 kHz experiment, through the scenario files and the CLI.
        for name, limit in (("experiment_1khz", 25e-6), ("experiment_1khz_fast", 200e-6)):
            d = self.out(name)
            self.run_ok("run", scenario(name), "--out", d)
            m = self.metrics(d)
            self.assertLessEqual(m["steady_peak_error_m"], limit, name)
            self.assertLessEqual(m["max_abs_current_mA"], 50.0 + 1e-9, name)
            with open(os.path.join(d, "trace.csv")) as f:
                header = f.readline().strip().split(",")
            for c in REQUIRED_COLUMNS:
                self.assertIn(c, header)
            # The resolved scenario reproduces the sampled run exactly (same seed, same noise).
            d2 = self.out(name + "_again")
            self.run_ok("run", os.path.join(d, "scenario.toml"), "--out", d2)
            with open(os.path.join(d, "trace.csv")) as a, open(os.path.join(d2, "trace.csv")) as b:
                self.assertEqual(a.read(), b.read(), name)

    def test_sampled_output_interval_decimates_the_trace_only(self):
        full, sparse = self.out("full"), self.out("sparse")
        self.run_ok("run", scenario("experiment_1khz"), "--out", full)
        self.run_ok("run", scenario("experiment_1khz"), "--set", "sim.output_interval_s=0.01", "--out", sparse)
        with open(os.path.join(full, "trace.csv")) as f:
            rows_full = f.readlines()[1:]
        with open(os.path.join(sparse, "trace.csv")) as f:
            rows_sparse = f.readlines()[1:]
        self.assertEqual(len(rows_full), 4001)
        self.assertEqual(rows_sparse, rows_full[::10])
        for k in ("steady_peak_error_m", "peak_error_m", "max_abs_current_mA"):
            self.assertEqual(self.metrics(full)[k], self.metrics(sparse)[k], k)

    def test_sampled_noise_is_seeded(self):
        runs = {}
        for seed in ("1", "1", "2"):
            d = self.out(f"seed{len(runs)}")
            self.run_ok("run", scenario("experiment_1khz"), "--set", "sensors.position.noise_std_m=2e-6",
                        "--set", f"sim.seed={seed}", "--set", "sim.duration_s=0.5", "--out", d)
            with open(os.path.join(d, "trace.csv")) as f:
                runs[d] = f.read()
        a, b, c = runs.values()
        self.assertEqual(a, b)
        self.assertNotEqual(a, c)

    def test_sampled_rules_name_the_key(self):
        d = self.out("bad_sampled")
        cases = [
            (["--set", "axis.sample_time_s=0"], "axis.sample_time_s"),
            (["--set", "axis.sample_time_s=10"], "<= sim.duration_s"),
            (["--set", "controller.sample_time_s=0.001"], "was renamed to 'axis.sample_time_s'"),
            (["--set", "controller.kappa=1.5"], "controller.kappa: must be in (0, 1]"),
            (["--set", "controller.law_lead_samples=-1"], "controller.law_lead_samples"),
            (["--set", "sensors.position.adc_bits=40"], "sensors.position.adc_bits: must be in 0..31"),
            (["--set", "actuator.spool.order=3"], "actuator.spool.order"),
            (["--set", "sim.seed=-1"], "sim.seed: must be >= 0 (got -1)"),
            (["--set", "axis.rated_current_mA=0"], "axis.rated_current_mA: must be finite and > 0 (got 0)"),
            (["--set", "sim.output_interval_s=0.0015"], "sim.output_interval_s: in sim.mode = \"sampled\" it must be a whole"),
            (["--set", "controller.type=lqr"], "one of"),
        ]
        for args, needle in cases:
            r = ehs("run", scenario("experiment_1khz"), *args, "--out", d)
            self.assertEqual(r.returncode, 2, (args, r.stderr))
            self.assertIn(needle, r.stderr, args)
        self.assert_nothing_written(d)

    def test_compare_table2(self):
        # One scenario, every controller, comparison.md/json, per-controller runs and figures.
        d = self.out("t2")
        r = self.run_ok("compare", scenario("table2"), "--out", d)
        with open(os.path.join(d, "comparison.json")) as f:
            comp = json.load(f)
        names = [c["controller"] for c in comp["controllers"]]
        self.assertEqual(names, ["proposed", "backstepping", "backstepping_1khz", "backstepping_tuned", "pid", "ladrc"])
        fields = ["peak_error_m", "steady_peak_error_m", "rms_error_m", "phase_lag_s", "peak_current_mA",
                  "current_total_variation_mA"]
        by = {}
        for c in comp["controllers"]:
            self.assertTrue(c["completed"], c)
            for k in fields:
                self.assertIn(k, c)
            by[c["controller"]] = c
            for fn in ("trace.csv", "metrics.json", "scenario.toml", "position.png"):
                self.assertTrue(os.path.getsize(os.path.join(d, c["controller"], fn)) > 0, (c["controller"], fn))
        self.assertTrue(os.path.exists(os.path.join(d, "proposed", "estimates.png")))
        self.assertFalse(os.path.exists(os.path.join(d, "pid", "estimates.png")))  # a PID has no z1..z4 estimate
        with open(os.path.join(d, "comparison.png"), "rb") as f:
            self.assertEqual(f.read(8), b"\x89PNG\r\n\x1a\n")
        p, b = by["proposed"], by["backstepping"]
        # The method beats the printed baseline; the printed gains chatter at 1 kHz (rated current, huge TV).
        self.assertLess(p["steady_peak_error_m"], 0.5 * b["steady_peak_error_m"])
        self.assertLess(p["peak_error_m"], b["peak_error_m"])
        self.assertAlmostEqual(b["peak_current_mA"], 50.0)
        self.assertGreater(b["current_total_variation_mA"], 50 * p["current_total_variation_mA"])
        with open(os.path.join(d, "comparison.md")) as f:
            md = f.read()
        self.assertIn("| backstepping_tuned |", md)
        self.assertIn(f"proposed / backstepping: peak {p['peak_error_m'] / b['peak_error_m']:.3f}", md)
        # A controller's resolved scenario reproduces its run with `ehs run`.
        d2 = self.out("t2_tuned")
        self.run_ok("run", os.path.join(d, "backstepping_tuned", "scenario.toml"), "--out", d2)
        with open(os.path.join(d, "backstepping_tuned", "trace.csv")) as a, open(os.path.join(d2, "trace.csv")) as b2:
            self.assertEqual(a.read(), b2.read())

    def test_compare_pressure_from_sensor_or_observer(self):
        res = {}
        for src in ("sensor", "observer"):
            d = self.out("p_" + src)
            # Gains that suit the observer's lag too (docs/baselines.md: "tuned, p from HGESO").
            gains = ["backstepping.k0b=1e5", "backstepping.k1b=400", "backstepping.k2b=700",
                     "backstepping.velocity_filter_rad_s=300", "backstepping.observer_bandwidth_rad_s=1000"]
            sets = [a for g in gains for a in ("--set", g)]
            self.run_ok("compare", scenario("table2"), "--controllers", "backstepping", "--set",
                        f"backstepping.pressure={src}", *sets, "--set", "sim.duration_s=2", "--no-plots", "--out", d)
            with open(os.path.join(d, "comparison.json")) as f:
                res[src] = json.load(f)["controllers"][0]
            self.assertTrue(res[src]["completed"])
            self.assertLess(res[src]["steady_peak_error_m"], 1e-4)
        self.assertNotEqual(res["sensor"]["steady_peak_error_m"], res["observer"]["steady_peak_error_m"])
        # Without a pressure sensor, the sensor source is refused; the observer one runs.
        d = self.out("nosensor")
        r = ehs("compare", scenario("table2"), "--controllers", "backstepping", "--set",
                "sensors.pressure.enabled=false", "--no-plots", "--out", d)
        self.assertEqual(r.returncode, 2, r.stderr)
        self.assertIn("backstepping.pressure: \"sensor\" needs sensors.pressure.enabled = true", r.stderr)
        self.assert_nothing_written(d)
        self.run_ok("compare", scenario("table2"), "--controllers", "backstepping", "--set",
                    "sensors.pressure.enabled=false", "--set", "backstepping.pressure=observer", "--set",
                    "sim.duration_s=1", "--no-plots", "--out", d)

    def test_compare_bad_input(self):
        d = self.out("cmp_bad")
        os.makedirs(d)
        with open(os.path.join(d, "keep.txt"), "w") as f:
            f.write("old\n")
        cases = [
            (["--controllers", "proposed,lqr"], "unknown controller 'lqr': must be one of: proposed, backstepping"),
            (["--controllers", "pid,pid"], "'pid' is listed twice"),
            (["--controllers", "pid,,ladrc"], "empty name"),
            (["--set", "sim.mode=continuous"], "a comparison"),
            (["--set", "pid.kp=-1"], "pid.kp: must be finite and >= 0"),
            (["--set", "ladrc.order=4"], "ladrc.order: must be in 1..3 (got 4)"),
            (["--set", "backstepping.k2b=0"], "backstepping.k2b: must be finite and > 0"),
            (["--set", "backstepping.observer_bandwidth_rad_s=-1"], "backstepping.observer_bandwidth_rad_s"),
            (["--set", "pid.anti_windup=clamp"], "one of: back_calculation, conditional, none"),
        ]
        for args, needle in cases:
            r = ehs("compare", scenario("table2"), *args, "--no-plots", "--out", d)
            self.assertEqual(r.returncode, 2, (args, r.stderr))
            self.assertIn(needle, r.stderr, args)
        self.assertEqual(os.listdir(d), ["keep.txt"])
        r = ehs("compare", scenario("fig1_sine"), "--no-plots", "--out", self.out("cont"))
        self.assertEqual(r.returncode, 2)
        self.assertIn("sim.mode", r.stderr)

    def test_non_hurwitz_observer_refused(self):
        d = self.out("bad")
        r = ehs("run", os.path.join(SRC, "scenarios", "examples", "printed_observer_gains.toml"), "--out", d)
        self.assertEqual(r.returncode, 2)
        self.assertIn("not Hurwitz", r.stderr)
        self.assert_nothing_written(d)
        r = ehs("run", scenario("fig1_sine"), "--set", "observer.l2=-2.66e6", "--out", d)
        self.assertEqual(r.returncode, 2)
        self.assertIn("not Hurwitz", r.stderr)

    def test_unknown_keys_suggest_nearest(self):
        d = self.out("bad")
        r = ehs("run", scenario("fig1_sine"), "--set", "controler.k4=0", "--out", d)
        self.assertEqual(r.returncode, 2)
        self.assertIn("did you mean 'controller.k4'", r.stderr)
        path = self.out("typo.toml")
        with open(path, "w") as f:
            f.write("[plant]\nbeta = 1.8e9\n")
        r = ehs("run", path, "--out", d)
        self.assertEqual(r.returncode, 2)
        self.assertIn("unknown key 'plant.beta'", r.stderr)
        self.assertIn("plant.beta_e", r.stderr)
        self.assert_nothing_written(d)

    def test_bad_values_name_the_setting_and_rule(self):
        d = self.out("bad")
        cases = [
            (["--set", "plant.m=-1"], "plant.m: must be finite and > 0"),
            (["--set", "controller.k1=abc"], "controller.k1"),
            (["--set", "uncertainty.Vt=-1.5"], "uncertainty.Vt"),
            (["--set", "sim.rel_tol=2"], "sim.rel_tol"),
            (["--set", "reference.type=ramp"], "one of: sine, step"),
            (["--set", "observer.bandwidth_rad_s=-5"], "observer.bandwidth_rad_s"),
            (["--set", "observer.l1=1", "--set", "observer.bandwidth_rad_s=100"], "two ways"),
            (["--set", "nonsense"], "KEY=VALUE"),
        ]
        for args, needle in cases:
            r = ehs("run", scenario("fig1_sine"), *args, "--out", d)
            self.assertEqual(r.returncode, 2, (args, r.stderr))
            self.assertIn(needle, r.stderr, args)
        self.assert_nothing_written(d)
        syntax = self.out("syntax.toml")
        with open(syntax, "w") as f:
            f.write("[plant\nm = 1\n")
        r = ehs("run", syntax, "--out", d)
        self.assertEqual(r.returncode, 2)
        self.assertIn("syntax.toml:1", r.stderr)
        r = ehs("run", self.out("missing.toml"), "--out", d)
        self.assertEqual(r.returncode, 2)
        self.assertIn("cannot open", r.stderr)

    def test_divergence_exit_3_and_nothing_half_written(self):
        d = self.out("div")
        os.makedirs(d)
        with open(os.path.join(d, "trace.csv"), "w") as f:
            f.write("old results\n")
        # A stroke equal to the amplitude: allowed (a reference beyond the stroke is refused), left by the tracking error.
        r = ehs("run", scenario("fig1_sine"), "--set", "axis.stroke_m=0.02", "--out", d)
        self.assertEqual(r.returncode, 3, r.stderr)
        self.assertIn("piston left the stroke", r.stderr)
        self.assertIn("t = ", r.stderr)
        self.assertIn("x1 = ", r.stderr)
        # Nothing lost, nothing half-written.
        self.assertEqual(sorted(os.listdir(d)), ["trace.csv"])
        with open(os.path.join(d, "trace.csv")) as f:
            self.assertEqual(f.read(), "old results\n")

    def test_reproduce_writes_summary_and_figures(self):
        scen = self.out("scen")
        os.makedirs(scen)
        for name in ("fig1_sine", "fig4_step", "table2"):
            with open(scenario(name)) as f:
                text = f.read()
            with open(os.path.join(scen, name + ".toml"), "w") as f:
                f.write(text.replace("duration_s = 4.0", "duration_s = 1.0").replace("duration_s = 6.0",
                                                                                      "duration_s = 1.0"))
        d = self.out("results")
        self.run_ok("reproduce", "--scenarios", scen, "--out", d)
        with open(os.path.join(d, "summary.md")) as f:
            summary = f.read()
        for name in ("fig1_sine", "fig4_step"):
            self.assertIn(name, summary)
            for fn in ("trace.csv", "metrics.json", "scenario.toml", "position.png", "estimates.png"):
                p = os.path.join(d, name, fn)
                self.assertTrue(os.path.getsize(p) > 0, p)
        with open(os.path.join(d, "fig1_sine", "position.png"), "rb") as f:
            self.assertEqual(f.read(8), b"\x89PNG\r\n\x1a\n")
        # A scenario with compare.controllers is reproduced as a comparison (Table II, Figs. 7-9).
        for fn in ("comparison.md", "comparison.json", "comparison.png", "proposed/position.png",
                   "proposed/estimates.png", "backstepping/position.png", "ladrc/trace.csv"):
            self.assertTrue(os.path.getsize(os.path.join(d, "table2", fn)) > 0, fn)
        self.assertIn("table2/backstepping_tuned", summary)
        # A failing reproduction leaves the previous results untouched.
        with open(os.path.join(scen, "zz_bad.toml"), "w") as f:
            f.write("[controller]\nk1 = -3\n")
        r = ehs("reproduce", "--scenarios", scen, "--out", d)
        self.assertEqual(r.returncode, 2)
        self.assertTrue(os.path.exists(os.path.join(d, "fig1_sine", "position.png")))
        self.assertEqual([n for n in os.listdir(self.tmp) if "staging" in n], [])

    def test_keys_reference_is_in_sync_with_docs(self):
        r = self.run_ok("keys")
        with open(os.path.join(SRC, "docs", "scenario-keys.md")) as f:
            self.assertEqual(r.stdout, f.read(), "docs/scenario-keys.md is stale: regenerate with `ehs keys`")
        for key in ("plant.beta_e", "friction.tanh_slope", "uncertainty.Vt", "observer.l4", "controller.k4"):
            self.assertIn(f"`{key}`", r.stdout)
        r = self.run_ok("keys", "--rules")
        with open(os.path.join(SRC, "docs", "input-rules.md")) as f:
            self.assertEqual(r.stdout, f.read(), "docs/input-rules.md is stale: regenerate with `ehs keys --rules`")
        self.assertNotIn("(not refused from this base)", r.stdout)


if __name__ == "__main__":
    EHS, SRC = sys.argv[1], sys.argv[2]
    unittest.main(argv=[sys.argv[0], "-v"])
