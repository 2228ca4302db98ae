#!/usr/bin/python3
# SPDX-License-Identifier: BSD-3-Clause
"""Every figure of a results directory (what `ehs reproduce` runs): `python3 -m ehs.plot DIR` with
the package found by scripts/_find_ehs.py (source tree: python/; installed: the prefix's
Python package directory).

usage: plot_results.py DIR [--jobs N] [--only runs|comparisons] [--quiet] [--titles]
(what `ehs reproduce` runs on its staging directory once the runs are written; the figures are
drawn on a concurrent.futures process pool: ehs/plot/_tree.py)
Exit status 0 every figure drawn, 1 a figure failed, 2 bad arguments or nothing to draw.
Needs Debian's python3-matplotlib and python3-numpy (/usr/bin/python3). docs/figures.md.
"""
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import _find_ehs  # noqa: E402,F401  (the package: source tree or installed prefix)
from ehs.plot._tree import main  # noqa: E402

if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
