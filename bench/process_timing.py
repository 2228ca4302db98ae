# SPDX-License-Identifier: BSD-3-Clause
"""One whole process, timed: wall time from fork to exit and its rusage (shared by the bench_*.py scripts)."""

import os
import sys
import time


def run_once(argv, who):
    """Runs argv with stdout to /dev/null; returns (wall s, rusage). Exits naming `who` if it fails."""
    t0 = time.perf_counter()
    pid = os.fork()
    if pid == 0:
        try:
            devnull = os.open(os.devnull, os.O_WRONLY)
            os.dup2(devnull, 1)
            os.execv(argv[0], argv)
        finally:
            os._exit(127)
    _, status, ru = os.wait4(pid, 0)
    wall = time.perf_counter() - t0
    code = os.waitstatus_to_exitcode(status)
    if code != 0:
        sys.exit(f"{who}: {' '.join(argv)} exited with {code}")
    return wall, ru
