#!/usr/bin/python3
# SPDX-License-Identifier: BSD-3-Clause
"""The numbers docs/design-tools.md quotes from `ehs tune` and `ehs check` are what the tools print
now (rerun here): the bound (49) and the largest epsilon, the computed eigenvalues of A_eta, and the
spectral radius of the unbounded-k_d design.

usage: docs_numbers_test.py EHS_BINARY SOURCE_DIR
"""
import os
import re
import subprocess
import sys
import unittest

EHS = SRC = None


def doc():
    with open(os.path.join(SRC, "docs", "design-tools.md"), encoding="utf-8") as fh:
        return " ".join(fh.read().split())


def run(*args):
    return subprocess.run([EHS, *args], capture_output=True, text=True, timeout=120).stdout


class DesignToolsNumbers(unittest.TestCase):
    def test_tune_bound_49_and_eigenvalues(self):
        out = run("tune", "--wn", "387.3", "--zeta", "1.033")
        m = re.search(r"epsilon < ([0-9.e+-]+): NOT satisfied .*largest epsilon with these l_i: ([0-9.e+-]+)\)", out)
        self.assertIsNotNone(m, out)
        text = doc()
        self.assertIn(f"epsilon < {m.group(1)}", text)
        self.assertIn(f"largest epsilon with these l_i {m.group(2)}", text)
        eig = re.search(r"eig\(A_eta\) = (-[0-9.]+)\+0i, (-[0-9.]+)\+([0-9.]+)i, \S+, (-[0-9.]+)\+0i", out)
        self.assertIsNotNone(eig, out)
        self.assertIn(f"{eig.group(1)}, {eig.group(2)} +-{float(eig.group(3)):.3f}i, {eig.group(4)}", text)

    def test_check_radius_of_unbounded_kd(self):
        out = run("check", os.path.join(SRC, "scenarios", "paper", "experiment_1khz.toml"), "--set", "controller.kappa=inf")
        m = re.search(r"max ([0-9.]+) \(t = [0-9.]+ s\), median ([0-9.]+)", out)
        self.assertIsNotNone(m, out)
        radius = f"{float(m.group(1)):.2f}"
        text = doc()
        self.assertIn(f"radius {radius} (max; median {float(m.group(2)):.1f})", text)
        self.assertIn(f"| {radius}, unstable |", text)


if __name__ == "__main__":
    EHS, SRC = sys.argv[1], sys.argv[2]
    unittest.main(argv=[sys.argv[0], "-v"])
