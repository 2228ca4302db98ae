#!/usr/bin/python3
# SPDX-License-Identifier: BSD-3-Clause
"""ehs excite, identify and recovery end to end (docs/identification.md): the excitation log of
experiment_1khz_fast's simulated axis is identified, identified.toml runs and feeds ehs montecarlo
(its [montecarlo] box loads); bad logs and bad settings are refused with exit 2, naming the line
and column or the key, and leave --out as it was. Usage: cli_identify_test.py EHS_BINARY SOURCE_DIR."""
import csv
import json
import os
import shutil
import subprocess
import sys
import tempfile
import tomllib
import unittest

EHS = None
SRC = None


def scenario():
    return os.path.join(SRC, "scenarios", "paper", "experiment_1khz_fast.toml")


def ehs(*args):
    return subprocess.run([EHS, *args], capture_output=True, text=True, timeout=300)


class Identify(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.mkdtemp(prefix="ehs-identify-")
        cls.excite = os.path.join(cls.tmp, "excite")
        r = ehs("excite", scenario(), "--out", cls.excite, "--set", "excitation.duration_s=6",
                "--set", "sensors.position.noise_std_m=2e-6", "--set", "sensors.pressure.noise_std_Pa=2e4")
        assert r.returncode == 0, r.stderr
        cls.log = os.path.join(cls.excite, "log.csv")
        cls.id = os.path.join(cls.tmp, "id")
        r = ehs("identify", cls.log, "--scenario", scenario(), "--out", cls.id)
        assert r.returncode == 0, r.stderr
        cls.stdout = r.stdout

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.tmp, ignore_errors=True)

    def test_excite_writes_the_rig_log_and_the_profile(self):
        with open(self.log) as f:
            rows = list(csv.DictReader(f))
        self.assertEqual(list(rows[0].keys()), ["time_s", "current_mA", "position_m", "load_pressure_Pa"])
        self.assertEqual(len(rows), 6001)
        # The position is an ADC reading: a multiple of the 12-bit step over +-43 mm.
        q = 0.086 / 4096
        for r in rows[::500]:
            k = (float(r["position_m"]) + 0.043) / q
            self.assertAlmostEqual(k, round(k), places=6)
        with open(os.path.join(self.excite, "profile.csv")) as f:
            prof = list(csv.DictReader(f))
        self.assertEqual(len(prof), 6001)
        self.assertLessEqual(max(abs(float(p["excitation_mA"])) for p in prof), 3.0 + 1e-12)
        with open(os.path.join(self.excite, "profile.h")) as f:
            h = f.read()
        self.assertIn("#define EHS_EXCITATION_SAMPLES 6001u", h)
        values = h[h.index("{") + 1:h.index("};")].replace("f", "").split(",")
        values = [float(v) for v in values if v.strip()]
        self.assertEqual(len(values), 6001)
        for k in (0, 100, 4321, 6000):
            self.assertAlmostEqual(values[k], float(prof[k]["excitation_mA"]), places=5)
        if shutil.which("cc"):
            src = os.path.join(self.tmp, "use.c")
            with open(src, "w") as f:
                f.write('#include "profile.h"\nint main(void) { return ehs_excitation_mA[0] != 0.0f; }\n')
            r = subprocess.run(["cc", "-std=c99", "-Wall", "-Werror", "-I", self.excite, src, "-o",
                                os.path.join(self.tmp, "use")], capture_output=True, text=True)
            self.assertEqual(r.returncode, 0, r.stderr)
        with open(os.path.join(self.excite, "excitation.json")) as f:
            self.assertEqual(json.load(f)["duration_s"], 6)

    def test_outputs(self):
        self.assertEqual(sorted(os.listdir(self.id)), ["fit.csv", "fit.json", "fit.png", "identified.toml"])
        with open(os.path.join(self.id, "fit.csv")) as f:
            rows = list(csv.DictReader(f))
        # The fit's own simulation: within a few noise levels of the log everywhere.
        worst = max(abs(float(r["simulated_position_m"]) - float(r["position_m"])) for r in rows)
        self.assertLess(worst, 40e-6)

    def test_identified_groups_are_close_to_the_truth(self):
        with open(os.path.join(self.id, "fit.json")) as f:
            fit = json.load(f)
        g = {x["name"]: x for x in fit["groups"]}
        # The scenario's true plant: docs/paper-deviations.md item 5 pattern on Table I.
        m, k, b, ap = 12.0, 4000.0, 800.0, 4.812e-4
        truth = {"a1": k / m, "a2": b / m, "a3": ap / m, "F_L": 1000.0}
        for name, t in truth.items():
            self.assertLess(abs(g[name]["estimate"] - t) / t, 0.05, name)
            lo, hi = g[name]["ci95"]
            self.assertLess(lo, g[name]["estimate"])
            self.assertGreater(hi, g[name]["estimate"])
        self.assertIn("a1   =", self.stdout)

    def test_identified_scenario_runs_and_feeds_montecarlo(self):
        path = os.path.join(self.id, "identified.toml")
        with open(path, "rb") as f:
            t = tomllib.load(f)
        self.assertEqual(t["montecarlo"]["default_relative"], 0.0)
        self.assertIn("uncertainty.kv", t["montecarlo"]["ranges"])
        r = ehs("run", path, "--set", "sim.duration_s=0.5", "--out", os.path.join(self.tmp, "run"))
        self.assertEqual(r.returncode, 0, r.stderr)
        r = ehs("montecarlo", path, "--runs", "3", "--set", "sim.duration_s=0.5", "--out",
                os.path.join(self.tmp, "mc"), "--no-plots")
        self.assertEqual(r.returncode, 0, r.stderr)

    @unittest.skipIf(os.environ.get("EHS_SANITIZE"), "a 20 s identification: slow under sanitizers")
    def test_workflow_design_for_the_identified_axis(self):
        """docs/identification.md's workflow: from one 20 s excitation log, the Table I design without
        an input-gain factor reaches <= 100 um steady peak on the identified plant and on the
        scenario's true plant, passes ehs check (stable), and holds every draw of the identified box
        (none diverges, worst <= 2x)."""
        ex, idd = os.path.join(self.tmp, "wf-excite"), os.path.join(self.tmp, "wf-id")
        r = ehs("excite", scenario(), "--out", ex, "--set", "sensors.position.noise_std_m=2e-6",
                "--set", "sensors.pressure.noise_std_Pa=2e4")
        self.assertEqual(r.returncode, 0, r.stderr)
        r = ehs("identify", os.path.join(ex, "log.csv"), "--scenario", scenario(), "--out", idd, "--no-plots")
        self.assertEqual(r.returncode, 0, r.stderr)
        design = ["--set", "controller.input_gain_factor=1", "--set", "controller.k1=299.76421871114377",
                  "--set", "controller.k2=500.3975812888562", "--set", "controller.k3=350",
                  "--set", "controller.kappa=0.55", "--set", "observer.bandwidth_rad_s=2000",
                  "--set", "controller.law_lead_samples=0"]
        ident = os.path.join(idd, "identified.toml")
        r = ehs("run", ident, *design, "--out", os.path.join(self.tmp, "wf-run"))
        self.assertEqual(r.returncode, 0, r.stderr)
        with open(os.path.join(self.tmp, "wf-run", "metrics.json")) as f:
            nominal = json.load(f)["steady_peak_error_m"]
        self.assertLess(nominal, 100e-6)
        # The pre-flight check passes it (docs/identification.md: with law_lead_samples 0.5 the gain
        # margin on b_u was x1.16, "marginal"; a simulated plant with 16 % more valve gain doubled the error).
        r = ehs("check", ident, *design)
        self.assertEqual(r.returncode, 0, r.stdout + r.stderr)
        self.assertIn(": stable", r.stdout.splitlines()[0])
        # The same design on the scenario's true plant (its uncertainty pattern), the controller's model the estimate.
        with open(ident, "rb") as f:
            est = tomllib.load(f)["plant"]
        with open(scenario(), "rb") as f:
            orig = tomllib.load(f)
        truth_sets = []
        for k, v in est.items():
            # A key the scenario file leaves out (plant.area_ratio) has its default, as the estimate.
            t = orig["plant"].get(k, v) * (1 + orig.get("uncertainty", {}).get(k, 0.0))
            truth_sets += ["--set", f"plant.{k}={v!r}", "--set", f"uncertainty.{k}={t / v - 1!r}"]
        r = ehs("run", scenario(), *truth_sets, *design, "--out", os.path.join(self.tmp, "wf-truth"))
        self.assertEqual(r.returncode, 0, r.stderr)
        with open(os.path.join(self.tmp, "wf-truth", "metrics.json")) as f:
            self.assertLess(json.load(f)["steady_peak_error_m"], 100e-6)
        mc = os.path.join(self.tmp, "wf-mc")
        r = ehs("montecarlo", ident, *design, "--runs", "100", "--seed", "1", "--threads", "2", "--out", mc, "--no-plots")
        self.assertEqual(r.returncode, 0, r.stderr)
        with open(os.path.join(mc, "runs.csv")) as f:
            runs = list(csv.DictReader(f))
        self.assertEqual(len(runs), 100)
        self.assertTrue(all(x["outcome"] == "ok" for x in runs), [x["outcome"] for x in runs])
        self.assertLess(max(float(x["steady_peak_error_m"]) for x in runs), 2 * nominal)

    def bad_log(self, name, mutate):
        with open(self.log) as f:
            lines = f.read().splitlines()
        lines = mutate(lines)
        path = os.path.join(self.tmp, name + ".csv")
        with open(path, "w") as f:
            f.write("\n".join(lines) + "\n")
        out = os.path.join(self.tmp, "out-" + name)
        shutil.copytree(self.id, out)  # a previous result: kept as it was
        with open(os.path.join(out, "fit.json")) as f:
            before = f.read()
        r = ehs("identify", path, "--scenario", scenario(), "--out", out)
        self.assertEqual(r.returncode, 2, r.stderr)
        self.assertEqual(sorted(os.listdir(out)), sorted(os.listdir(self.id)))
        with open(os.path.join(out, "fit.json")) as f:
            self.assertEqual(f.read(), before)
        self.assertEqual([e for e in os.listdir(self.tmp) if "staging" in e], [])
        return r.stderr

    def test_nan_is_named_by_line_and_column(self):
        def nan(lines):
            f = lines[5].split(",")
            f[2] = "nan"
            lines[5] = ",".join(f)
            return lines
        self.assertIn("line 6, column 'position_m': must be finite", self.bad_log("nan", nan))

    def test_missing_column_is_named(self):
        def drop(lines):
            return [",".join(l.split(",")[:2] + l.split(",")[3:]) for l in lines]
        self.assertIn("the required column 'position_m' is missing", self.bad_log("nocol", drop))

    def test_time_going_back_is_named(self):
        def back(lines):
            lines[10], lines[11] = lines[11], lines[10]
            return lines
        self.assertIn("line 12, column 'time_s': the time must increase strictly", self.bad_log("back", back))

    def test_too_short(self):
        self.assertIn("too short", self.bad_log("short", lambda lines: lines[:300]))

    def test_constant_current_names_the_group(self):
        def flat(lines):
            out = [lines[0]]
            for l in lines[1:]:
                f = l.split(",")
                f[1] = "0.5"
                out.append(",".join(f))
            return out
        self.assertIn("group b_u (valve gain)", self.bad_log("flat", flat))

    def test_bad_excitation_setting(self):
        r = ehs("excite", scenario(), "--out", os.path.join(self.tmp, "bad"), "--set", "excitation.f_end_Hz=900")
        self.assertEqual(r.returncode, 2, r.stderr)
        self.assertIn("excitation.f_end_Hz: must be < half the sample rate, 500 Hz (got 900)", r.stderr)
        r = ehs("excite", scenario(), "--out", os.path.join(self.tmp, "bad"), "--set", "excitation.amplitud_mA=1")
        self.assertEqual(r.returncode, 2, r.stderr)
        self.assertIn("did you mean 'excitation.amplitude_mA'?", r.stderr)
        self.assertFalse(os.path.exists(os.path.join(self.tmp, "bad")))

    def test_validation_fraction_out_of_its_rule_is_refused(self):
        out = os.path.join(self.tmp, "out-badval")
        shutil.copytree(self.id, out)  # a previous result: kept as it was
        with open(os.path.join(out, "fit.json")) as f:
            before = f.read()
        for value, message in (("0.7", "identify.validation_fraction: must be in [0, 0.5] (the held-out part at "
                                       "least segment_s long) (got 0.7)"),
                               ("0.05", "identify.validation_fraction: must leave a held-out part at least "
                                        "identify.segment_s = 0.5 s long (got 0.05 of the log's 6 s: 0.299 s)")):
            r = ehs("identify", self.log, "--scenario", scenario(), "--out", out, "--validation-fraction", value)
            self.assertEqual(r.returncode, 2, r.stderr)
            self.assertIn(message, r.stderr)
            with open(os.path.join(out, "fit.json")) as f:
                self.assertEqual(f.read(), before)

    def test_validation_on_the_held_out_rows(self):
        out = os.path.join(self.tmp, "val")
        r = ehs("identify", self.log, "--scenario", scenario(), "--out", out, "--validation-fraction", "0.25",
                "--no-plots")
        self.assertEqual(r.returncode, 0, r.stderr)
        with open(os.path.join(out, "fit.json")) as f:
            fit = json.load(f)
        v = fit["validation"]
        self.assertEqual((fit["fit_rows"], v["first_row"], v["rows"], v["windows"]), (4501, 4501, 1500, 3))
        self.assertEqual(fit["residuals"]["position"]["samples"], 4501)  # the fit saw only its rows
        # On its own (6) plant the identified model predicts the held-out position to a few ADC steps
        # (21 um), far better than the nominal plant (+-20 % away, docs/paper-deviations.md item 5).
        self.assertLess(v["position_rms_um"], 30.0)
        self.assertLess(v["position_rms_um"], 0.5 * v["nominal_position_rms_um"])
        self.assertIn("validation on the held-out", r.stdout)
        self.assertIn("position error rms", r.stdout)
        with open(os.path.join(out, "fit.csv")) as f:
            rows = list(csv.DictReader(f))
        held = [x for x in rows if x["validation"] == "1"]
        self.assertEqual(len(held), 1500)
        e = [float(x["simulated_position_m"]) - float(x["position_m"]) for x in held]
        self.assertAlmostEqual((sum(x * x for x in e) / len(e)) ** 0.5 * 1e6, v["position_rms_um"], places=3)

    def test_velocity_ramps_and_the_friction_fit(self):
        ex, fr = os.path.join(self.tmp, "ramps"), os.path.join(self.tmp, "friction")
        sets = ["--set", "excitation.signal=velocity_ramps", "--set", "excitation.ramp_plateaus=6",
                "--set", "excitation.ramp_speed_min_m_per_s=0.01"]
        r = ehs("excite", scenario(), "--out", ex, *sets)
        self.assertEqual(r.returncode, 0, r.stderr)
        with open(os.path.join(ex, "profile.csv")) as f:
            prof = list(csv.DictReader(f))
        xs = [float(p["setpoint_m"]) for p in prof]
        self.assertAlmostEqual(min(xs), -0.012, places=9)
        self.assertAlmostEqual(max(xs), 0.012, places=9)
        with open(os.path.join(ex, "profile.h")) as f:
            h = f.read()
        self.assertIn("ehs_excitation_setpoint_m[EHS_EXCITATION_SAMPLES]", h)
        if shutil.which("cc"):
            src = os.path.join(self.tmp, "ramps.c")
            with open(src, "w") as f:
                f.write('#include "profile.h"\nint main(void) { return ehs_excitation_setpoint_m[0] != 0.0f; }\n')
            r = subprocess.run(["cc", "-std=c99", "-Wall", "-Werror", "-I", ex, src, "-o",
                                os.path.join(self.tmp, "ramps-use")], capture_output=True, text=True)
            self.assertEqual(r.returncode, 0, r.stderr)
        r = ehs("identify", os.path.join(ex, "log.csv"), "--scenario", scenario(), "--friction", "--out", fr, *sets)
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertIn("fc = 51.3 (given", r.stdout)
        with open(os.path.join(fr, "friction.json")) as f:
            j = json.load(f)
        self.assertEqual(len(j["plateaus"]), 12)
        self.assertLess(abs(j["friction"]["fs_N"] / 621.4 - 1), 0.1)
        with open(os.path.join(fr, "friction.toml"), "rb") as f:
            self.assertIn("fs", tomllib.load(f)["friction"])
        # The same log read with another [excitation] (a chirp): refused, exit 2, nothing written.
        bad = os.path.join(self.tmp, "friction-bad")
        r = ehs("identify", os.path.join(ex, "log.csv"), "--scenario", scenario(), "--friction", "--out", bad)
        self.assertEqual(r.returncode, 2, r.stderr)
        self.assertIn('excitation.signal must be "velocity_ramps"', r.stderr)
        self.assertFalse(os.path.exists(bad))

    def test_identify_replaces_its_own_result(self):
        out = os.path.join(self.tmp, "again")
        shutil.copytree(self.id, out)
        r = ehs("identify", self.log, "--scenario", scenario(), "--out", out, "--sigmas", "2")
        self.assertEqual(r.returncode, 0, r.stderr)
        with open(os.path.join(out, "fit.json")) as f:
            self.assertEqual(json.load(f)["montecarlo_sigmas"], 2.0)

    def test_recovery_one_draw(self):
        out = os.path.join(self.tmp, "rec")
        r = ehs("recovery", scenario(), "--out", out, "--draws", "1", "--set", "excitation.duration_s=4")
        self.assertEqual(r.returncode, 0, r.stderr)
        with open(os.path.join(out, "recovery.md")) as f:
            md = f.read()
        self.assertIn("| h2 |", md)
        self.assertIn("1 of 1", md)


    def test_model_option_outside_its_rule_is_refused(self):
        out = os.path.join(self.tmp, "out-badmodel")
        r = ehs("identify", self.log, "--scenario", scenario(), "--out", out, "--model", "seven")
        self.assertEqual(r.returncode, 2, r.stderr)
        self.assertIn('identify.model: must be one of: 6, two_chamber (got "seven")', r.stderr)
        self.assertFalse(os.path.exists(out))

    @unittest.skipIf(os.environ.get("EHS_SANITIZE"), "a two-chamber identification: slow under sanitizers")
    def test_two_chamber_fit_end_to_end(self):
        # The single-rod two-chamber axis: a 4 s multisine log with p_A and p_B, the two-chamber
        # fit, and identified.toml runs on the identified two-chamber plant.
        sr = os.path.join(SRC, "scenarios", "axes", "single_rod_1khz.toml")
        ex = os.path.join(self.tmp, "sr-excite")
        r = ehs("excite", sr, "--out", ex, "--set", "excitation.signal=multisine", "--set", "excitation.f_end_Hz=30",
                "--set", "excitation.duration_s=4", "--set", "excitation.amplitude_mA=10",
                "--set", "excitation.log_chamber_pressures=true")
        self.assertEqual(r.returncode, 0, r.stderr)
        log = os.path.join(ex, "log.csv")
        with open(log) as f:
            self.assertEqual(f.readline().strip(),
                             "time_s,current_mA,position_m,load_pressure_Pa,pressure_A_Pa,pressure_B_Pa")
        # A log without the chamber pressures is refused naming the column, nothing written.
        out = os.path.join(self.tmp, "sr-id-bad")
        r = ehs("identify", self.log, "--scenario", sr, "--out", out, "--model", "two_chamber")
        self.assertEqual(r.returncode, 2, r.stderr)
        self.assertIn("the log has no 'pressure_A_Pa' column", r.stderr)
        self.assertFalse(os.path.exists(out))
        out = os.path.join(self.tmp, "sr-id")
        r = ehs("identify", log, "--scenario", sr, "--out", out, "--model", "two_chamber", "--no-plots",
                "--max-relative-std-error", "10")
        self.assertEqual(r.returncode, 0, r.stderr)
        with open(os.path.join(out, "fit.json")) as f:
            fit = json.load(f)
        self.assertEqual([g["name"] for g in fit["groups"]], ["a1", "a2", "a3", "c_A", "c_B", "K", "C_i", "F_L"])
        with open(os.path.join(out, "identified.toml"), "rb") as f:
            idt = tomllib.load(f)
        self.assertEqual(idt["true_plant"]["model"], "two_chamber")
        self.assertAlmostEqual(idt["plant"]["m"], 20.0, delta=0.4)  # the shipped plant's 20 kg
        r = ehs("run", os.path.join(out, "identified.toml"), "--out", os.path.join(self.tmp, "sr-run"))
        self.assertEqual(r.returncode, 0, r.stderr)


if __name__ == "__main__":
    EHS, SRC = sys.argv[1], sys.argv[2]
    unittest.main(argv=sys.argv[:1])
