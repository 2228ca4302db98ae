#!/usr/bin/python3
# SPDX-License-Identifier: BSD-3-Clause
"""`ehs export --format c|json` carries controller.input_gain_factor as its own field (C ABI 1.5:
ehs_rt_params.input_gain_factor), with kv_m_per_mA the scenario's plant.kv (nothing folded), and
the C header names the scenario file without its directories (no absolute path). That the
controllers made from the export, the JSON and the TOML step alike is tests/cli/cli_export_test.py.

usage: export_fields_test.py EHS_BINARY SOURCE_DIR
"""
import json
import os
import re
import subprocess
import sys
import unittest

EHS = SRC = None


def export(*args):
    r = subprocess.run([EHS, "export", *args], capture_output=True, text=True, timeout=60)
    if r.returncode != 0:
        raise AssertionError(r.stderr)
    return r.stdout


class ExportFields(unittest.TestCase):
    def scenario(self):
        return os.path.abspath(os.path.join(SRC, "scenarios", "paper", "experiment_1khz.toml"))

    def test_c_has_the_factor_and_the_plants_kv(self):
        c = export(self.scenario(), "--format", "c", "--set", "controller.input_gain_factor=2.5",
                   "--set", "plant.kv=1.25e-05")
        self.assertRegex(c, r"\.input_gain_factor = 2\.5, /\* \[-\] controller\.input_gain_factor \*/")
        self.assertRegex(c, r"\.kv_m_per_mA = 1\.25e-05, /\* \[m/mA\] plant\.kv \*/")
        # The header's ABI version (input_gain_factor arrived with 0x00010005).
        with open(os.path.join(SRC, "include", "ehs", "rt", "ehs_rt.h")) as f:
            abi = re.search(r"#define EHS_RT_ABI_VERSION (0x[0-9a-fA-F]+)u", f.read()).group(1)
        self.assertGreaterEqual(int(abi, 16), 0x00010005)
        self.assertIn("ABI " + abi, c)

    def test_json_has_the_factor(self):
        j = json.loads(export(self.scenario(), "--format", "json", "--set", "controller.input_gain_factor=2.5"))
        self.assertEqual(j["controller"]["input_gain_factor"], 2.5)

    def test_no_absolute_path(self):
        c = export(self.scenario(), "--format", "c")
        self.assertNotIn(os.path.dirname(self.scenario()), c)
        self.assertNotIn(SRC, c)
        self.assertIn("from experiment_1khz.toml:", c)
        self.assertIsNone(re.search(r"from /", c))


if __name__ == "__main__":
    EHS, SRC = sys.argv[1], os.path.abspath(sys.argv[2])
    unittest.main(argv=[sys.argv[0], "-v"])
