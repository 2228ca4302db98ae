# SPDX-License-Identifier: BSD-3-Clause
"""Whether a call releases the GIL: a Python thread counts while it runs (shared by the tests)."""

import threading
import time


def count_during(call):
    """Runs call() while a second thread counts. Returns (call's result, wall s, counts during the
    call, the counter's rate with the GIL free, measured first while the main thread sleeps)."""
    count = [0]
    stop = threading.Event()

    def counter():
        while not stop.is_set():
            count[0] += 1

    th = threading.Thread(target=counter)
    th.start()
    try:
        time.sleep(0.2)  # the counter's rate with the GIL free (the main thread sleeps)
        c0 = count[0]
        time.sleep(0.2)
        free_rate = (count[0] - c0) / 0.2
        c1 = count[0]
        t0 = time.perf_counter()
        result = call()
        wall = time.perf_counter() - t0
        during = count[0] - c1
    finally:
        stop.set()
        th.join()
    return result, wall, during, free_rate
