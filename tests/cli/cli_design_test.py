#!/usr/bin/python3
# SPDX-License-Identifier: BSD-3-Clause
"""End-to-end tests of the design tools: usage cli_design_test.py EHS_BINARY SOURCE_DIR."""
import csv
import json
import os
import shlex
import shutil
import subprocess
import sys
import tempfile
import unittest

EHS = None
SRC = None
STABLE, MARGINAL, UNSTABLE = 0, 4, 5


def ehs(*args):
    return subprocess.run([EHS, *args], capture_output=True, text=True, timeout=600)


def read_csv(path):
    with open(path) as f:
        return list(csv.DictReader(f))


def scenario(name):
    return os.path.join(SRC, "scenarios", "paper", name + ".toml")


class Design(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.mkdtemp(prefix="ehs-design-")

    def tearDown(self):
        shutil.rmtree(self.tmp, ignore_errors=True)

    def out(self, name):
        return os.path.join(self.tmp, name)

    def write(self, name, text):
        p = self.out(name)
        with open(p, "w") as f:
            f.write(text)
        return p

    def short_experiment(self, extra="", duration=1.0):
        with open(scenario("experiment_1khz")) as f:
            text = f.read()
        text = text.replace("duration_s = 4.0", f"duration_s = {duration}")
        return self.write("short.toml", text + extra)

    # -- ehs check -----------------------------------------------------------------------------

    def test_check_agrees_with_simulation(self):
        """Four designs the simulation runs well and eight it does not; the check must say so.

        Full-length runs (4 s / 2 s): the shipped robust 1 kHz design's largest radius is 0.9696 (the
        threshold of marginal is 0.97; observer 2250 or 2750 rad/s give 0.988 / 0.971, marginal)."""
        short = []
        cases = [  # (scenario, settings, simulation is good)
            ("experiment_1khz", [], True),
            ("experiment_1khz_fast", [], True),
            ("experiment_1khz", ["--set", "controller.kappa=0.7"], True),
            ("experiment_1khz", ["--set", "controller.kappa=1.0"], True),
            ("experiment_1khz", ["--set", "observer.bandwidth_rad_s=500"], False),
            ("experiment_1khz", ["--set", "observer.bandwidth_rad_s=1000"], False),
            ("experiment_1khz", ["--set", "observer.bandwidth_rad_s=2000"], False),
            ("experiment_1khz", ["--set", "axis.sample_time_s=0.002", "--set", "sim.output_interval_s=0.002"],
             False),
            ("experiment_1khz", ["--set", "controller.law_lead_samples=1.2"], False),
            ("experiment_1khz_fast", ["--set", "observer.bandwidth_rad_s=1000"], False),
            # k_d unbounded at 1 kHz: the paper's (13) without the sampled bound
            ("experiment_1khz", ["--set", "controller.kappa=inf"], False),
            ("experiment_1khz_fast", ["--set", "controller.kappa=inf"], False),
        ]
        for name, sets, good in cases:
            with self.subTest(name=name, sets=sets):
                d = self.out("run")
                r = ehs("run", scenario(name), *sets, *short, "--out", d)
                if r.returncode == 0:
                    with open(os.path.join(d, "metrics.json")) as f:
                        m = json.load(f)
                    # the shipped designs give 17.9 / 172.9 um (slow / fast sine); the bad ones 0.37 mm
                    # and more, or divergence
                    limit = 250e-6 if name == "experiment_1khz_fast" else 150e-6
                    sim_good = m["steady_peak_error_m"] < limit
                    self.assertEqual(m["check_verdict"] == "stable", good, m)
                else:
                    self.assertEqual(r.returncode, 3, r.stderr)
                    sim_good = False
                    self.assertIn("warning: the pre-flight check finds this design", r.stderr)
                self.assertEqual(sim_good, good, f"simulation of {name} {sets}: {r.stdout} {r.stderr}")
                c = ehs("check", scenario(name), *sets, *short, "--json", self.out("check.json"))
                self.assertEqual(c.returncode == STABLE, good, c.stdout + c.stderr)
                if not good:
                    self.assertIn(c.returncode, (MARGINAL, UNSTABLE), c.stdout + c.stderr)
                    self.assertIn("reason:", c.stdout)
                with open(self.out("check.json")) as f:
                    j = json.load(f)
                self.assertEqual(j["check"]["verdict"] == "stable", good)
                if "controller.kappa=inf" in sets:
                    self.assertEqual(j["check"]["kd_bound_rad_s"], None)  # inf: JSON null
                    self.assertIn("controller.kappa: inf", c.stdout)

    def test_check_reports_margins_and_current(self):
        r = ehs("check", scenario("experiment_1khz"), "--json", self.out("c.json"))
        self.assertEqual(r.returncode, STABLE, r.stdout + r.stderr)
        with open(self.out("c.json")) as f:
            c = json.load(f)["check"]
        self.assertLess(c["max_spectral_radius"], 1.0)
        self.assertGreater(c["delay_margin_s"], 0.0)
        self.assertLess(c["gain_margin_low"], 1.0)
        self.assertGreater(c["gain_margin_high"], 1.0)
        self.assertGreater(c["max_current_mA"], 1.0)
        self.assertEqual(c["rated_current_mA"], 50.0)
        self.assertAlmostEqual(c["kd_bound_rad_s"], 150.0)
        self.assertIn("delay margin", r.stdout)

    def test_check_refuses_what_it_cannot_analyse(self):
        r = ehs("check", scenario("fig1_sine"))
        self.assertEqual(r.returncode, 2)
        self.assertIn("sim.mode", r.stderr)
        r = ehs("check", scenario("experiment_1khz"), "--set", "controller.type=ladrc")
        self.assertEqual(r.returncode, 2)
        self.assertIn("controller.type", r.stderr)

    def test_check_worst_case_names_a_combination(self):
        f = self.short_experiment('\n[montecarlo]\ndefault_relative = 0.0\n[montecarlo.ranges]\n'
                                  '"uncertainty.Ap" = { distribution = "uniform", relative = 0.2 }\n'
                                  '"uncertainty.kv" = { distribution = "uniform", relative = 0.2 }\n')
        r = ehs("check", f, "--worst-case", "--random-points", "2", "--json", self.out("w.json"))
        self.assertIn(r.returncode, (STABLE, MARGINAL, UNSTABLE), r.stderr)
        self.assertIn("worst:", r.stdout)
        with open(self.out("w.json")) as fh:
            w = json.load(fh)["worst_case"]
        self.assertEqual(w["points_evaluated"], 4 + 4 + 2)  # screening, 2^2 vertices, random
        self.assertIn("uncertainty.", w["combination"])
        self.assertTrue(w["replay"].startswith("ehs check "))

    # -- ehs tune ------------------------------------------------------------------------------

    def test_tune_prints_a_scenario_fragment_that_runs(self):
        import math
        import tomllib
        wn = math.sqrt(300.0 * 500.0)
        zeta = 800.0 / (2.0 * wn)
        r = ehs("tune", scenario("experiment_1khz"), "--wn", repr(wn), "--zeta", repr(zeta), "--observer-bandwidth", "2750",
                "--json", self.out("t.json"))
        self.assertEqual(r.returncode, 0, r.stderr)
        frag = tomllib.loads(r.stdout)
        self.assertAlmostEqual(frag["controller"]["k1"], 300.0, places=6)
        self.assertAlmostEqual(frag["controller"]["k2"], 500.0, places=6)
        with open(self.out("t.json")) as f:
            j = json.load(f)
        self.assertAlmostEqual(j["k1"] * j["k2"], wn * wn, delta=1e-9 * wn * wn)
        self.assertAlmostEqual(j["k1"] + j["k2"], 2 * zeta * wn, delta=1e-9 * wn)
        self.assertEqual((j["k1_alt"], j["k2_alt"]), (j["k2"], j["k1"]))
        self.assertAlmostEqual(j["kd_bound_rad_s"], 150.0)
        self.assertEqual(len(j["P_eta"]), 16)
        self.assertIn("(49)", r.stdout)
        sets = []
        for section, table in frag.items():
            for k, v in table.items():
                sets += ["--set", f"{section}.{k}={v!r}"]
        run = ehs("run", scenario("experiment_1khz"), *sets, "--out", self.out("tuned"))
        self.assertEqual(run.returncode, 0, run.stderr)
        with open(self.out("tuned/metrics.json")) as f:
            m = json.load(f)
        # The fragment's observer (tune's default 2000 rad/s) replaces the file's; the run must still
        # meet the experiment's target (tests/studies/test_experiment_1khz.cpp: 25 um).
        self.assertLess(m["steady_peak_error_m"], 25e-6)
        bad = ehs("tune", "--wn", "100", "--zeta", "0.7")
        self.assertEqual(bad.returncode, 2)
        self.assertIn("--zeta", bad.stderr)

    # -- ehs sweep -----------------------------------------------------------------------------

    def test_sweep_grid_rows_match_single_runs(self):
        f = self.short_experiment(duration=0.5)
        d = self.out("sw")
        r = ehs("sweep", f, "--key", "controller.kappa", "--values", "0.3,0.5", "--key2", "observer.bandwidth_rad_s",
                "--values2", "1500:2000:2", "--threads", "2", "--out", d, "--no-plots")
        self.assertEqual(r.returncode, 0, r.stderr)
        rows = read_csv(os.path.join(d, "sweep.csv"))
        self.assertEqual([(float(x["controller.kappa"]), float(x["observer.bandwidth_rad_s"])) for x in rows],
                         [(0.3, 1500.0), (0.5, 1500.0), (0.3, 2000.0), (0.5, 2000.0)])
        one = ehs("run", f, "--set", "controller.kappa=0.3", "--set", "observer.bandwidth_rad_s=2000", "--out", self.out("one"))
        self.assertEqual(one.returncode, 0, one.stderr)
        with open(self.out("one/metrics.json")) as fh:
            m = json.load(fh)
        self.assertEqual(float(rows[2]["steady_peak_error_m"]), m["steady_peak_error_m"])
        bad = ehs("sweep", f, "--key", "controller.kappa", "--values", "0.3,x", "--out", self.out("bad"), "--no-plots")
        self.assertEqual(bad.returncode, 2)
        self.assertIn("--values", bad.stderr)

    def test_sweep_frequency_gives_the_frequency_response(self):
        # The former 1 kHz design (input-gain factor 1, observer 2000 rad/s, lead 0.5), which tracks
        # 0.5 to 2 Hz on the scenario's plant; the shipped robust design of experiment_1khz is for the
        # slow sine (it tracks 1 Hz at 89 um and diverges at 1.25 Hz and above there, docs/design-tools.md).
        f = self.short_experiment(duration=2.0)
        with open(f) as fh:
            text = fh.read()
        text = (text.replace("input_gain_factor = 2.7", "input_gain_factor = 1.0")
                .replace("bandwidth_rad_s = 2500.0", "bandwidth_rad_s = 2000.0")
                .replace("law_lead_samples = 0.8 ", "law_lead_samples = 0.5 "))
        self.assertIn("input_gain_factor = 1.0", text)
        self.assertIn("bandwidth_rad_s = 2000.0", text)
        self.assertIn("law_lead_samples = 0.5 ", text)
        with open(f, "w") as fh:
            fh.write(text)
        d = self.out("fr")
        r = ehs("sweep", f, "--key", "reference.frequency_Hz", "--values", "0.5:2:2:log", "--out", d)
        self.assertEqual(r.returncode, 0, r.stderr)
        rows = read_csv(os.path.join(d, "sweep.csv"))
        self.assertEqual(len(rows), 2)
        for x in rows:
            self.assertLess(abs(float(x["phase_lag_deg"])), 5.0)
            self.assertAlmostEqual(float(x["error_to_amplitude"]), float(x["steady_peak_error_m"]) / 0.02)
            self.assertGreater(float(x["sensitivity_27_normalised"]), 0.99)  # w_n = 387 rad/s >> 2 pi 2 Hz
        self.assertLess(float(rows[0]["steady_peak_error_m"]), float(rows[1]["steady_peak_error_m"]))
        for png in ("sweep.png", "frequency_response.png"):
            self.assertTrue(os.path.exists(os.path.join(d, png)), png)

    # -- ehs montecarlo --------------------------------------------------------------------------

    def montecarlo(self, f, d, *args):
        r = ehs("montecarlo", f, "--out", d, "--no-plots", *args)
        self.assertEqual(r.returncode, 0, r.stdout + r.stderr)
        return r

    def test_shipped_1khz_design_holds_over_the_box(self):
        """The shipped experiment_1khz (controller.input_gain_factor 2.7, docs/design-tools.md): 40 draws
        of the default +-20 % box, full 4 s runs, none diverges and the worst steady peak error is
        <= 100 um (1000 draws: 0 diverged, worst 48.8 um). The former design (factor 1) diverged on
        about 1 draw in 40 (26 of 1000), so a regression to it is likely to be caught here."""
        d = self.out("mc_shipped")
        self.montecarlo(scenario("experiment_1khz"), d, "--runs", "40", "--seed", "1", "--threads", "2")
        rows = read_csv(os.path.join(d, "runs.csv"))
        self.assertEqual(len(rows), 40)
        self.assertEqual([r["outcome"] for r in rows], ["ok"] * 40)
        worst = max(float(r["steady_peak_error_m"]) for r in rows)
        self.assertLessEqual(worst, 100e-6)
        with open(os.path.join(d, "summary.json")) as f:
            s = json.load(f)
        self.assertLessEqual(s["steady_peak_error_m"]["p90"], 2 * s["nominal"]["steady_peak_error_m"])

    def test_shipped_fast_1khz_design_holds_over_the_box(self):
        """The shipped experiment_1khz_fast (controller.input_gain_factor 1.56, docs/design-tools.md):
        200 draws of the default +-20 % box, full 2 s runs, none diverges (1000 draws: 0). The former
        design (factor 1, observer 2000 rad/s, lead 0.5, k1 / k2 300 / 500) diverged on 4 of these
        200 draws (27 of 1000), which the second half asserts, so the test can fail. The worst error
        is not bounded here: the draws with the valve gain below about 0.55 x the model's need more
        than the rated 50 mA for this sine (docs/design-tools.md)."""
        d = self.out("mc_fast")
        self.montecarlo(scenario("experiment_1khz_fast"), d, "--runs", "200", "--seed", "1", "--threads", "2")
        rows = read_csv(os.path.join(d, "runs.csv"))
        self.assertEqual(len(rows), 200)
        self.assertEqual([r["draw"] for r in rows if r["outcome"] != "ok"], [])
        with open(os.path.join(d, "summary.json")) as f:
            s = json.load(f)
        self.assertLessEqual(s["nominal"]["steady_peak_error_m"], 200e-6)  # the scenario's target
        self.assertLessEqual(s["steady_peak_error_m"]["p90"], 200e-6)
        former = self.out("mc_fast_former")
        self.montecarlo(scenario("experiment_1khz_fast"), former, "--runs", "200", "--seed", "1", "--threads", "2",
                        "--set", "controller.input_gain_factor=1", "--set", "observer.bandwidth_rad_s=2000",
                        "--set", "controller.law_lead_samples=0.5", "--set", "controller.k1=300",
                        "--set", "controller.k2=500", "--set", "controller.kappa=0.5")
        self.assertGreater(sum(r["outcome"] == "diverged" for r in read_csv(os.path.join(former, "runs.csv"))), 0)

    def test_montecarlo_is_independent_of_the_thread_count(self):
        f = self.short_experiment(duration=0.5)
        self.montecarlo(f, self.out("t1"), "--runs", "6", "--seed", "7", "--threads", "1")
        self.montecarlo(f, self.out("t2"), "--runs", "6", "--seed", "7", "--threads", "2")
        with open(self.out("t1/runs.csv"), "rb") as a, open(self.out("t2/runs.csv"), "rb") as b:
            ta, tb = a.read(), b.read()
        self.assertEqual(ta, tb)
        rows = list(read_csv(self.out("t1/runs.csv")))
        self.assertEqual([int(r["draw"]) for r in rows], list(range(6)))
        # Different seed, different draws.
        self.montecarlo(f, self.out("t3"), "--runs", "6", "--seed", "8", "--threads", "2")
        with open(self.out("t3/runs.csv"), "rb") as c:
            self.assertNotEqual(ta, c.read())

    def test_montecarlo_replay_line_reproduces_its_row(self):
        f = self.short_experiment(duration=0.5)
        d = self.out("mc")
        self.montecarlo(f, d, "--runs", "3", "--seed", "3", "--threads", "2", "--set", "controller.kappa=0.45")
        with open(os.path.join(d, "summary.md")) as fh:
            md = fh.read()
        lines = [l.strip() for l in md.splitlines() if l.strip().startswith("ehs run ")]
        self.assertGreaterEqual(len(lines), 1)
        rows = {r["draw"]: r for r in read_csv(os.path.join(d, "runs.csv"))}
        for line in lines[:2]:
            argv = shlex.split(line)
            self.assertIn("controller.kappa=0.45", argv)  # the study's own --set is part of the replay
            draw = argv[argv.index("--out") + 1].split("/")[-1]
            argv[argv.index("--out") + 1] = self.out("replay")
            r = ehs(*argv[1:])
            self.assertEqual(r.returncode, 0, r.stderr)
            with open(self.out("replay/metrics.json")) as fh:
                m = json.load(fh)
            for k in ("steady_peak_error_m", "peak_error_m", "rms_error_m", "steady_rms_error_m", "max_abs_current_mA"):
                self.assertEqual(float(rows[draw][k]), m[k], k)

    def test_montecarlo_summary_and_box(self):
        f = self.short_experiment(
            '\n[montecarlo]\ndefault_relative = 0.1\n[montecarlo.ranges]\n'
            '"load.value_N" = { distribution = "normal", absolute = 50.0 }\n'
            '"friction.cs" = { distribution = "normal", absolute = 1.0 }\n', duration=0.5)
        d = self.out("mc")
        self.montecarlo(f, d, "--runs", "8", "--seed", "1", "--threads", "2")
        with open(os.path.join(d, "summary.json")) as fh:
            s = json.load(fh)
        o = s["outcomes"]
        self.assertEqual(o["ok"] + o["diverged"] + o["refused"], 8)
        self.assertGreater(o["refused"], 0)  # friction.cs < 0 for about half the draws: refused, named
        for k in ("steady_peak_error_m", "rms_error_m", "max_abs_current_mA"):
            self.assertLessEqual(s[k]["p50"], s[k]["max"])
        box = {b["key"]: b for b in s["box"]}
        self.assertEqual(box["load.value_N"]["distribution"], "normal")
        self.assertEqual(box["load.value_N"]["width"], 50.0)
        self.assertAlmostEqual(box["uncertainty.Ap"]["width"], 0.1)
        self.assertEqual(box["uncertainty.Ap"]["center"], 0.0)
        rows = list(read_csv(os.path.join(d, "runs.csv")))
        refused = [r for r in rows if r["outcome"] == "refused"]
        self.assertTrue(all("friction.cs" in r["message"] for r in refused))
        self.assertTrue(all(-0.1 <= float(r["uncertainty.Ap"]) <= 0.1 for r in rows))
        self.assertFalse(os.path.exists(os.path.join(d, "traces")))

    def test_montecarlo_bad_table_is_bad_input(self):
        f = self.short_experiment('\n[montecarlo.ranges]\n"plant.nope" = { relative = 0.1 }\n')
        r = ehs("montecarlo", f, "--runs", "2", "--out", self.out("bad"), "--no-plots")
        self.assertEqual(r.returncode, 2)
        self.assertIn("plant.nope", r.stderr)
        self.assertFalse(os.path.exists(self.out("bad")))
        f = self.short_experiment('\n[montecarlo.ranges]\n"load.value_N" = { distribution = "cauchy", relative = 0.1 }\n')
        r = ehs("montecarlo", f, "--runs", "2", "--out", self.out("bad"), "--no-plots")
        self.assertEqual(r.returncode, 2)
        self.assertIn("distribution", r.stderr)


if __name__ == "__main__":
    EHS, SRC = sys.argv[1], sys.argv[2]
    unittest.main(argv=sys.argv[:1], verbosity=2)
