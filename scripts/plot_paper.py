#!/usr/bin/python3
# SPDX-License-Identifier: BSD-3-Clause
"""Figures of every run directory (trace.csv) at or below DIR: position and, for the proposed
controller, estimates, as PNG, PDF and SVG. Kept for `ehs compare` and old commands; the figures
live in the ehs.plot package (python/ehs/plot, docs/figures.md).

usage: plot_paper.py DIR   (= python3 -m ehs.plot --only runs DIR)
"""
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import _find_ehs  # noqa: E402,F401  (the package: source tree or installed prefix)
from ehs.plot._tree import main  # noqa: E402

if __name__ == "__main__":
    sys.exit(main(["--only", "runs", *sys.argv[1:]]))
