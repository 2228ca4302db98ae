#!/usr/bin/python3
# SPDX-License-Identifier: BSD-3-Clause
"""Comparison figure of every comparison directory (comparison.json + one run directory per
controller) at or below DIR, as PNG, PDF and SVG; nothing (exit 0) if there is none. The figure
lives in the ehs.plot package (python/ehs/plot, docs/figures.md).

usage: plot_compare.py DIR   (= python3 -m ehs.plot --only comparisons DIR)
"""
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import _find_ehs  # noqa: E402,F401  (the package: source tree or installed prefix)
from ehs.plot._tree import main  # noqa: E402

if __name__ == "__main__":
    sys.exit(main(["--only", "comparisons", *sys.argv[1:]]))
