#!/usr/bin/python3
# SPDX-License-Identifier: BSD-3-Clause
"""Figures of an `ehs montecarlo` directory: histogram of the steady peak error, and the steady
peak error against the three most influential parameters (summary.json's "influence"); PNG, PDF
and SVG with the captions in captions.md (ehs.plot.studies, docs/figures.md)."""
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import _find_ehs  # noqa: E402,F401  (the package: source tree or installed prefix)
from ehs.plot.studies import montecarlo_figures  # noqa: E402

if __name__ == "__main__":
    montecarlo_figures(sys.argv[1])
