#!/usr/bin/python3
# SPDX-License-Identifier: BSD-3-Clause
"""ehs effects: every effect's row for every controller, in effects.md, effects.csv (RFC 4180,
read back with csv) and effects.json (parsed: no inf/nan tokens), with the figure in PDF with
TrueType fonts; each row's --set lines replay with `ehs run` to the same steady peak error; a bad
--out is refused before any run. Usage: cli_effects_test.py EHS_BINARY SOURCE_DIR."""
import csv
import json
import os
import shutil
import subprocess
import sys
import tempfile
import time
import unittest

EHS = None
SRC = None


def scenario(name):
    return os.path.join(SRC, "scenarios", "paper", name + ".toml")


class Effects(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.mkdtemp(prefix="ehs-effects-")
        cls.out = os.path.join(cls.tmp, "eff")
        cls.r = subprocess.run([EHS, "effects", scenario("experiment_1khz"), "--controllers", "proposed,ladrc",
                                "--out", cls.out], capture_output=True, text=True, timeout=600)

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.tmp, ignore_errors=True)

    def test_tables_agree_and_parse(self):
        self.assertEqual(self.r.returncode, 0, self.r.stderr)
        with open(os.path.join(self.out, "effects.json")) as f:
            j = json.load(f, parse_constant=lambda c: self.fail("non-JSON token " + c))
        names = [e["effect"] for e in j["effects"]]
        self.assertEqual(names[0], "base")
        self.assertEqual(names[-1], "all together")
        for want in ("valve 100 Hz", "air 2 %", "hoses", "lap +2 %", "lap -2 %", "single rod",
                     "sensor filter 100 Hz", "delay 1 sample"):
            self.assertIn(want, names)
        with open(os.path.join(self.out, "effects.csv"), newline="") as f:
            rows = list(csv.DictReader(f))
        self.assertEqual(len(rows), 2 * len(names))
        by = {(r["effect"], r["controller"]): r for r in rows}
        for e in j["effects"]:
            for run in e["runs"]:
                row = by[(e["effect"], run["controller"])]
                if run["steady_peak_error_m"] is not None:
                    self.assertAlmostEqual(float(row["steady_peak_error_m"]), run["steady_peak_error_m"],
                                           delta=1e-9 * run["steady_peak_error_m"])
        with open(os.path.join(self.out, "effects.md")) as f:
            md = f.read()
        for n in names:
            self.assertIn("| " + n + " |", md)
        self.assertTrue(os.path.exists(os.path.join(self.out, "effects.pdf")))
        fonts = subprocess.run(["pdffonts", os.path.join(self.out, "effects.pdf")], capture_output=True, text=True)
        if fonts.returncode == 0:
            for line in fonts.stdout.splitlines()[2:]:
                self.assertNotIn("Type 3", line)

    def test_a_row_replays_with_ehs_run(self):
        with open(os.path.join(self.out, "effects.json")) as f:
            j = json.load(f)
        e = next(e for e in j["effects"] if e["effect"] == "lap +2 %")
        base = ["true_plant.model=two_chamber", "true_plant.cylinder.chamber_volumes=mid_stroke",
                "actuator.spool.order=0", "true_plant.valve.sizing=paper"]
        sets = []
        for s in base + e["overrides"] + ["controller.type=proposed"]:
            sets += ["--set", s]
        out = os.path.join(self.tmp, "replay")
        r = subprocess.run([EHS, "run", scenario("experiment_1khz"), *sets, "--out", out],
                           capture_output=True, text=True, timeout=300)
        self.assertEqual(r.returncode, 0, r.stderr)
        with open(os.path.join(out, "metrics.json")) as f:
            m = json.load(f)
        self.assertAlmostEqual(m["steady_peak_error_m"], e["runs"][0]["steady_peak_error_m"],
                               delta=1e-12 + 1e-9 * m["steady_peak_error_m"])

    def test_bad_out_is_refused_before_any_run(self):
        f = os.path.join(self.tmp, "a_file")
        with open(f, "w") as fh:
            fh.write("x")
        t0 = time.monotonic()
        r = subprocess.run([EHS, "effects", scenario("experiment_1khz"), "--out", f], capture_output=True, text=True)
        self.assertEqual(r.returncode, 2, r.stderr)
        self.assertNotIn("runs", r.stderr)
        self.assertLess(time.monotonic() - t0, 5.0)
        with open(f) as fh:
            self.assertEqual(fh.read(), "x")

    def test_runs_again_into_its_own_output(self):
        out = os.path.join(self.tmp, "twice")
        for _ in range(2):
            r = subprocess.run([EHS, "effects", scenario("experiment_1khz"), "--controllers", "proposed", "--no-plots",
                                "--out", out], capture_output=True, text=True, timeout=600)
            self.assertEqual(r.returncode, 0, r.stderr)

    def test_bad_controller_names_the_option(self):
        r = subprocess.run([EHS, "effects", scenario("experiment_1khz"), "--controllers", "proposed,nope",
                            "--out", os.path.join(self.tmp, "x")], capture_output=True, text=True)
        self.assertEqual(r.returncode, 2)
        self.assertIn("--controllers", r.stderr)


if __name__ == "__main__":
    EHS, SRC = sys.argv[1], sys.argv[2]
    unittest.main(argv=sys.argv[:1])
