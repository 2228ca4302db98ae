# SPDX-License-Identifier: BSD-3-Clause
"""python3 -m ehs.plot DIR [--jobs N]: figures for every run and comparison directory under DIR."""
import sys

from ehs.plot._tree import main

if __name__ == "__main__":
    sys.exit(main())
