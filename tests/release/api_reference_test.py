#!/usr/bin/python3
# SPDX-License-Identifier: BSD-3-Clause
"""The API reference (docs/Doxyfile.in) builds from the headers with warnings as errors, and has
the pages it should; a header with a Doxygen warning fails the build.

usage: api_reference_test.py DOXYGEN DOXYFILE   (the Doxyfile CMake configured)
"""
import os
import re
import subprocess
import sys
import tempfile
import unittest

DOXYGEN = DOXYFILE = None


def setting(text, key):
    return re.search(rf"^{key}\s*=\s*(.*)$", text, re.M).group(1).strip()


class ApiReference(unittest.TestCase):
    def test_builds_without_warnings(self):
        with open(DOXYFILE) as fh:
            text = fh.read()
        out = setting(text, "OUTPUT_DIRECTORY")
        r = subprocess.run([DOXYGEN, DOXYFILE], capture_output=True, text=True, timeout=240)
        self.assertEqual(r.returncode, 0, r.stdout + r.stderr)
        self.assertNotIn("warning:", r.stdout + r.stderr)
        html = os.path.join(out, "html")
        self.assertTrue(os.path.isfile(os.path.join(html, "index.html")))
        pages = os.listdir(html)
        for page in ("classehs_1_1rt_1_1HgesoBacksteppingController.html", "structehs_1_1rt_1_1AxisInput.html",
                     "ehs__rt_8h.html"):
            self.assertIn(page, pages)

    def test_a_warning_fails_the_build(self):
        with open(DOXYFILE) as fh:
            text = fh.read()
        with tempfile.TemporaryDirectory() as d:
            header = os.path.join(d, "bad.hpp")
            with open(header, "w") as fh:
                fh.write("/// Writes <controller>/trace.csv.\nvoid write_all();\n")
            cfg = os.path.join(d, "Doxyfile")
            text = re.sub(r"^INPUT\s*=.*$", f"INPUT = {header}", text, flags=re.M)
            text = re.sub(r"^USE_MDFILE_AS_MAINPAGE\s*=.*$", "", text, flags=re.M)
            text = re.sub(r"^OUTPUT_DIRECTORY\s*=.*$", f"OUTPUT_DIRECTORY = {d}/out", text, flags=re.M)
            with open(cfg, "w") as fh:
                fh.write(text)
            r = subprocess.run([DOXYGEN, cfg], capture_output=True, text=True, timeout=120)
        self.assertNotEqual(r.returncode, 0)
        self.assertIn("Unsupported xml/html tag <controller>", r.stdout + r.stderr)


if __name__ == "__main__":
    DOXYGEN, DOXYFILE = sys.argv[1], sys.argv[2]
    unittest.main(argv=[sys.argv[0], "-v"])
