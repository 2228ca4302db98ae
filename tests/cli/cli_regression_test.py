# SPDX-License-Identifier: BSD-3-Clause
"""Every paper scenario gives the metrics recorded before the schema refactoring.

tests/data/pre_refactor_metrics.json holds the metrics of `ehs run` (and, for table2, `ehs compare`)
of every scenarios/paper/*.toml as computed by the code before the settings were described by
their structs. The refactoring was meant to change no number: each metric must agree to 1e-9
relative. Where a shipped scenario has since been changed on purpose, PINNED gives the --set
overrides that restore the recorded settings (with the reason).

usage: cli_regression_test.py EHS SOURCE_DIR
"""
import json
import os
import subprocess
import sys
import tempfile
import unittest

EHS, SRC = sys.argv[1], sys.argv[2]
CVODE_RECORDED = ["sim.cvode.stability_limit_detection=false", "sim.cvode.linear_solver=sundials_dense"]
PINNED = {  # scenario -> ["key=value", ...]
    # The robust 1 kHz design (docs/design-tools.md): the controller assumes 2.7 x plant.kv, observer
    # 2500 rad/s (formerly 2750), law 0.8 sample ahead (formerly 0.9, which diverged at 1 Hz);
    # recorded with factor 1, 2000 rad/s and 0.5.
    # docs/paper-deviations.md item 14: the paper sines now start from rest (the reference faded in
    # over 0.5 s); the recorded metrics are those of the plain sine, which starts at full speed.
    "experiment_1khz": ["controller.input_gain_factor=1", "observer.bandwidth_rad_s=2000",
                        "controller.law_lead_samples=0.5", "reference.smooth_start_s=0"],
    # The robust 2 Hz design (docs/design-tools.md): factor 1.56, observer 1550 rad/s, lead 0.48,
    # k1 / k2 460 / 690, kappa 0.55; recorded with factor 1, 2000 rad/s, 0.5, 300 / 500 and 0.5.
    "experiment_1khz_fast": ["controller.input_gain_factor=1", "observer.bandwidth_rad_s=2000",
                             "controller.law_lead_samples=0.5", "controller.k1=300", "controller.k2=500",
                             "controller.kappa=0.5", "reference.smooth_start_s=0"],
    # docs/continuous-simulation.md: CVODE's stability limit detection is on by default and its
    # Newton systems are solved with Eigen's LU (fewer steps, less time); the recorded metrics are
    # those without detection and with SUNDIALS' dense solver.
    "fig1_sine": ["reference.smooth_start_s=0"] + CVODE_RECORDED,
    "fig3_fast_sine": ["reference.smooth_start_s=0"] + CVODE_RECORDED,
    "fig4_step": CVODE_RECORDED,
    "table2": ["reference.smooth_start_s=0"],
}


def sets(name):
    return [a for kv in PINNED.get(name, []) for a in ("--set", kv)]


class Regression(unittest.TestCase):
    def test_paper_scenarios_match_recorded_metrics(self):
        with open(os.path.join(SRC, "tests", "data", "pre_refactor_metrics.json")) as f:
            recorded = json.load(f)
        with tempfile.TemporaryDirectory() as tmp:
            got = {}
            for name in sorted({k.split("/")[0] for k in recorded}):
                path = os.path.join(SRC, "scenarios", "paper", name + ".toml")
                out = os.path.join(tmp, name)
                if any("/" in k and k.startswith(name + "/") for k in recorded):
                    cmd = [EHS, "compare", path, "--no-plots", "--out", out, *sets(name)]
                else:
                    cmd = [EHS, "run", path, "--out", out, *sets(name)]
                r = subprocess.run(cmd, capture_output=True, text=True, timeout=300)
                self.assertEqual(r.returncode, 0, r.stdout + r.stderr)
                for key in recorded:
                    if key == name:
                        mpath = os.path.join(out, "metrics.json")
                    elif key.startswith(name + "/"):
                        mpath = os.path.join(out, key.split("/", 1)[1], "metrics.json")
                    else:
                        continue
                    with open(mpath) as f:
                        got[key] = json.load(f)
            self.assertEqual(sorted(got), sorted(recorded))
            for key, want in recorded.items():
                for metric, value in want.items():
                    with self.subTest(run=key, metric=metric):
                        self.assertLessEqual(abs(got[key][metric] - value), 1e-9 * max(abs(value), 1e-300),
                                             f"{key} {metric}: {got[key][metric]!r} != {value!r}")


if __name__ == "__main__":
    unittest.main(argv=[sys.argv[0]])
