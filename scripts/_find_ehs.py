# SPDX-License-Identifier: BSD-3-Clause
"""Puts the Python package ehs on sys.path for the plotting scripts beside this file.

Source tree: <checkout>/python. Installed (scripts in <prefix>/share/ehs/scripts): the package
directory under the prefix (<prefix>/lib/python3.X/dist-packages or site-packages,
cmake/ehsPython.cmake), which the interpreter may not search for a prefix of its own.
"""
import glob
import os
import sys


def add():
    here = os.path.dirname(os.path.abspath(__file__))
    candidates = [os.path.join(here, os.pardir, "python")]
    prefix = os.path.join(here, os.pardir, os.pardir, os.pardir)
    candidates += sorted(glob.glob(os.path.join(prefix, "lib*", "python3*", "*-packages")))
    for c in candidates:
        if os.path.isfile(os.path.join(c, "ehs", "plot", "__init__.py")):
            sys.path.insert(0, os.path.normpath(c))
            return


add()
