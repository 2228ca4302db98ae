#!/usr/bin/python3
# SPDX-License-Identifier: BSD-3-Clause
"""Figures of an `ehs sweep` directory: the metrics against the swept value (one line style and
marker per value of the second key), and for reference.frequency_Hz the tracking error's frequency
response beside the sensitivity function (27); PNG, PDF and SVG with the captions in captions.md
(ehs.plot.studies, docs/figures.md)."""
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import _find_ehs  # noqa: E402,F401  (the package: source tree or installed prefix)
from ehs.plot.studies import sweep_figures  # noqa: E402

if __name__ == "__main__":
    sweep_figures(sys.argv[1])
